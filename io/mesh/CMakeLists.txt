# Scan meshes: PLY, OBJ, STL readers and writers. Standard library, threads and core only, so
# the fuzz build (clang, sanitizers) compiles just this.
add_library(handrig_io_mesh STATIC
  ply_reader.cpp
  ply_writer.cpp
  obj_reader.cpp
  obj_writer.cpp
  stl_reader.cpp
  stl_writer.cpp
  load_mesh.cpp
  validate_mesh.cpp
  internal/byte_sink.cpp
  internal/errors.cpp
  internal/file_bytes.cpp
  internal/text.cpp
  internal/weld.cpp)
handrig_target_layer(handrig_io_mesh io)
target_link_libraries(handrig_io_mesh PUBLIC handrig_core Threads::Threads)
