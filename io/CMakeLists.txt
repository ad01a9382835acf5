# File formats and the outside world, one library per family.
add_subdirectory(mesh)
add_subdirectory(report)
add_subdirectory(can)
add_subdirectory(gltf)
add_subdirectory(bvh)
