# The bottom of the house: the vocabulary io/ and compute/ share (the 25 joints, the landmarks,
# the mesh, the hand model, the keypoint conventions) and the small helpers every layer may use
# (atomic file writes, the parallel loop, huge pages, vertex normals). Standard library, threads
# and GLM only: nothing here may include another folder (tests/include_direction.sh).
add_library(handrig_core STATIC atomic_file.cpp vertex_normals.cpp)
target_include_directories(handrig_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_core PUBLIC glm::glm Threads::Threads)
