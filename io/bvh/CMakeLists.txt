# Takes as BVH motion capture (play --record TAKE.bvh, convert TAKE.glb -o TAKE.bvh).
add_library(handrig_io_bvh STATIC take_bvh.cpp)
target_include_directories(handrig_io_bvh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_io_bvh PUBLIC handrig_io_gltf glm::glm PRIVATE handrig_core)
