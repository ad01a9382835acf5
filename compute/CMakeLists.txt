# The algorithms: each stage a job with a CPU reference and, where it pays, a GPU pass.
add_library(handrig_compute STATIC
  device_mesh.cpp
  moments.cpp
  hand_norm.cpp
  hand_norm_pass.cpp
  profile.cpp
  peaks.cpp
  merge_tree.cpp
  frame.cpp
  mesh_boundary.cpp
  mesh_pieces.cpp
  flat_cap.cpp
  envelope_dips.cpp
  landmark_stages/stage_common.cpp
  landmark_stages/align.cpp
  landmark_stages/wrist.cpp
  landmark_stages/hand_boundary.cpp
  landmark_stages/tips_and_webs.cpp
  landmark_stages/contact_web.cpp
  landmark_stages/fused_thumb.cpp
  landmark_stages/curled_fingers.cpp
  landmark_stages/pinch.cpp
  landmark_stages/finger_lines.cpp
  landmark_stages/palm_side.cpp
  landmark_stages/finger_profiles.cpp
  landmark_stages/joints.cpp
  landmark_stages/soft_peak.cpp
  landmark_stages/plausibility.cpp
  landmark_stages/output.cpp
  landmark_finder.cpp)
handrig_target_layer(handrig_compute compute)
target_link_libraries(handrig_compute PUBLIC handrig_core handrig_engine handrig_shaders glm::glm Threads::Threads PRIVATE Eigen3::Eigen)

# The joint-frame rule, the hand skeleton, pose, forward kinematics and sensor layouts (CPU, double precision).
add_library(handrig_kinematics STATIC joint_frames.cpp hand_kinematics.cpp sensor_layout.cpp)
handrig_target_layer(handrig_kinematics compute)
target_link_libraries(handrig_kinematics PUBLIC handrig_core glm::glm PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)

add_subdirectory(rig)
add_subdirectory(play)
