# Playback: GPU skinning (LBS, DQS) with CPU references, and sensors -> joint transforms.
add_library(handrig_play STATIC
  dq_skinning.cpp
  skin_pass.cpp
  oct_normal.cpp
  pose_solver.cpp
  chain_ik.cpp
  model_pose.cpp)
handrig_target_layer(handrig_play compute)
target_link_libraries(handrig_play PUBLIC handrig_rig handrig_kinematics handrig_engine handrig_shaders glm::glm PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)
