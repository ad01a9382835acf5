# The application: what the handrig subcommands do, as one library that the command
# (tools/handrig: options only), the Python module (tools/python), the tests and the benchmarks
# link. One scan through the rig (rig_pipeline) and folders of them (batch, batch_inputs); the
# live session (play_source, play_session) that play and serve --source share; the device choice.
find_package(OpenSSL REQUIRED)
add_library(handrig_app STATIC
  landmark_options.cpp
  rig_pipeline.cpp
  peak_memory.cpp
  batch_inputs.cpp
  play_source.cpp
  play_session.cpp
  device.cpp
  play.cpp
  serve.cpp
  batch.cpp)
target_include_directories(handrig_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_app
  PUBLIC handrig_engine handrig_compute handrig_rig handrig_play handrig_io_mesh handrig_io_gltf handrig_io_can
  PRIVATE handrig_io_report handrig_io_bvh handrig_figures handrig_serve handrig_core PkgConfig::CAIRO OpenSSL::Crypto spdlog::spdlog nlohmann_json::nlohmann_json)
# serve answers / with the embedded viewer when tools/viewer could build it.
if(TARGET handrig_viewer_assets)
  target_link_libraries(handrig_app PRIVATE handrig_viewer_assets)
  target_compile_definitions(handrig_app PRIVATE HANDRIG_HAVE_VIEWER=1)
endif()
