# The rig: skeleton with WebXR joint frames, automatic skin weights (CPU reference + GPU pass),
# linear blend skinning, the playback mesh and the model it all fills (deformation measures: tests/).
add_library(handrig_rig STATIC
  skeleton.cpp
  vertex_graph.cpp
  skin_bones.cpp
  skin_weights.cpp
  skin_weights_pass.cpp
  skinning.cpp
  hand_model.cpp
  simplify.cpp
  surface_deviation.cpp
  rig.cpp)
handrig_target_layer(handrig_rig compute)
target_link_libraries(handrig_rig PUBLIC handrig_compute handrig_kinematics handrig_engine handrig_shaders glm::glm Threads::Threads
                      PRIVATE Eigen3::Eigen meshoptimizer::meshoptimizer)
