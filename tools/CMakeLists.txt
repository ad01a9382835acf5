# Executables: the handrig command (tools/handrig: one file per subcommand, its options over the
# application library in tools/app) and the benchmarks; the libraries they share.
# tools/ is the top of the house: every target here sees the whole source tree (the libraries
# below expose only their layer's include root, cmake/Layers.cmake).
include_directories(${PROJECT_SOURCE_DIR})
add_subdirectory(synth)
add_subdirectory(figures)
add_subdirectory(testhands)
# Test support shared by tests and benches: the landmark accuracy harness.
add_subdirectory(testkit)
add_subdirectory(sim)
# serve: the HTTP server and the browser viewer (embedded at build time: tools/viewer/README.md).
add_subdirectory(viewer)
add_subdirectory(serve)
add_subdirectory(app)
# blender_draco: libextern_draco.so, the Draco decoder Blender's glTF importer loads.
add_subdirectory(blender_draco)

add_executable(handrig
  handrig/main.cpp
  handrig/landmark_flags.cpp
  handrig/cmd_devices.cpp
  handrig/cmd_generate.cpp
  handrig/cmd_rig.cpp
  handrig/cmd_batch.cpp
  handrig/cmd_play.cpp
  handrig/cmd_serve.cpp
  handrig/cmd_sim.cpp
  handrig/cmd_can_decode.cpp
  handrig/cmd_can_capacity.cpp
  handrig/cmd_inspect.cpp
  handrig/cmd_convert.cpp)
target_link_libraries(handrig PRIVATE handrig_app handrig_synth handrig_sim handrig_compute handrig_engine handrig_io_report
                                      handrig_io_mesh handrig_io_gltf handrig_io_bvh handrig_io_can handrig_core
                                      CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)

if(HANDRIG_BUILD_BENCHMARKS)
  add_executable(bench_passes bench/bench_passes.cpp)
  target_link_libraries(bench_passes PRIVATE handrig_compute handrig_io_mesh)
  # Scan loading per format and size, against raw file-read speed measured in the same run.
  add_executable(bench_mesh_load bench/bench_mesh_load.cpp)
  target_link_libraries(bench_mesh_load PRIVATE handrig_io_mesh)
  add_executable(bench_can bench/bench_can.cpp)
  target_link_libraries(bench_can PRIVATE handrig_sim handrig_io_can Threads::Threads)
  # The rig's stages on generated hands: skin weights GPU vs CPU reference, playback simplification.
  add_executable(bench_rig bench/bench_rig.cpp)
  target_link_libraries(bench_rig PRIVATE handrig_rig handrig_synth CLI11::CLI11)
  # The playback simplification on a rigged model: stage timings and quality against the full mesh.
  add_executable(bench_simplify bench/bench_simplify.cpp)
  target_link_libraries(bench_simplify PRIVATE handrig_rig handrig_io_gltf CLI11::CLI11)
  # handrig batch: pipelined against sequential on the same generated scans.
  add_executable(bench_batch bench/bench_batch.cpp)
  target_link_libraries(bench_batch PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_batch PRIVATE HANDRIG_BIN_PATH="$<TARGET_FILE:handrig>")
  add_dependencies(bench_batch handrig)
  # Playback skinning (LBS, DQS): GPU pass vs a 2-thread CPU loop, per frame and under paced input.
  add_executable(bench_skin bench/bench_skin.cpp)
  target_link_libraries(bench_skin PRIVATE handrig_play CLI11::CLI11)
  # Scan to model against draco_encoder; with --with-others, issue 17's whole table in one run.
  add_executable(bench_scan bench/bench_scan.cpp)
  target_link_libraries(bench_scan PRIVATE handrig_rig handrig_io_mesh CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_scan PRIVATE HANDRIG_BIN_PATH="$<TARGET_FILE:handrig>"
                             BENCH_SKIN_PATH="$<TARGET_FILE:bench_skin>" BENCH_RIG_PATH="$<TARGET_FILE:bench_rig>"
                             BENCH_BATCH_PATH="$<TARGET_FILE:bench_batch>")
  add_dependencies(bench_scan handrig bench_skin bench_rig bench_batch)
  # handrig serve on loopback: downloads/s vs a bare TCP server, live fan-out latency vs one client.
  add_executable(bench_serve bench/bench_serve.cpp)
  target_link_libraries(bench_serve PRIVATE handrig_serve CLI11::CLI11)
  target_compile_definitions(bench_serve PRIVATE HANDRIG_BIN_PATH="$<TARGET_FILE:handrig>")
  add_dependencies(bench_serve handrig)
endif()

if(HANDRIG_BUILD_BENCHMARKS)
  # Landmark accuracy and stability on generated and external hands (the harness: tools/testkit).
  add_executable(bench_landmarks bench/bench_landmarks.cpp)
  target_link_libraries(bench_landmarks PRIVATE handrig_testkit_external handrig_io_report spdlog::spdlog)
endif()
if(HANDRIG_BUILD_BENCHMARKS)
  # Draco hand-model files against Debian's draco_encoder/draco_decoder (package draco).
  add_executable(bench_draco bench/bench_draco.cpp)
  target_link_libraries(bench_draco PRIVATE handrig_io_gltf handrig_rig handrig_synth ${HANDRIG_DRACO_TARGET} Eigen3::Eigen)
  # A model written in 1-8 parts (the writer itself), serial and parallel: time, memory, bytes.
  add_executable(bench_draco_parts bench/bench_draco_parts.cpp)
  target_link_libraries(bench_draco_parts PRIVATE handrig_app handrig_io_gltf CLI11::CLI11)
endif()
if(HANDRIG_PYTHON)
  # The Python module over handrig_app's rig pipeline (README: Python).
  add_subdirectory(python)
endif()
if(HANDRIG_BUILD_BENCHMARKS)
  # Issue 11's jitter taken apart: a test hand and its 5 um copy, where the stages first differ.
  add_executable(jitter_probe bench/jitter_probe.cpp)
  target_link_libraries(jitter_probe PRIVATE handrig_testkit_external spdlog::spdlog)
endif()
