# The personal hand model file: glTF 2.0 binary with KHR_draco_mesh_compression (Draco 1.5.5).
add_library(handrig_io_gltf STATIC
  atomic_file.cpp
  draco_stream.cpp
  glb_container.cpp
  read_hand_model_glb.cpp
  skeleton.cpp
  skin_weights.cpp
  skin_slots.cpp
  write_hand_model_glb.cpp
  take_glb.cpp
  read_take_glb.cpp)
handrig_target_layer(handrig_io_gltf io)
target_compile_definitions(handrig_io_gltf PRIVATE HANDRIG_VERSION="${PROJECT_VERSION}")
# Draco's scene headers include Eigen, which Debian's libdraco-dev does not pull in.
target_link_libraries(handrig_io_gltf
  PUBLIC glm::glm
  PUBLIC handrig_core
  PRIVATE ${HANDRIG_DRACO_TARGET} Eigen3::Eigen nlohmann_json::nlohmann_json)
