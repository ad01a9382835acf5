# Takes as BVH motion capture (play --record TAKE.bvh, convert TAKE.glb -o TAKE.bvh).
add_library(handrig_io_bvh STATIC take_bvh.cpp)
handrig_target_layer(handrig_io_bvh io)
target_link_libraries(handrig_io_bvh PUBLIC handrig_io_gltf glm::glm PRIVATE handrig_core)
