# The bottom of the house: the vocabulary io/ and compute/ share (the 25 joints, the landmarks,
# the mesh, the hand model, the keypoint conventions) and the small helpers every layer may use
# (atomic file writes, the parallel loop, huge pages, vertex normals). Standard library, threads
# and GLM only: nothing here may include another folder (its include root holds core/ alone:
# cmake/Layers.cmake).
add_library(handrig_core STATIC atomic_file.cpp parallel_for.cpp vertex_normals.cpp)
handrig_target_layer(handrig_core core)
target_link_libraries(handrig_core PUBLIC glm::glm Threads::Threads)
