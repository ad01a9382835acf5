# The synthetic hand scan generator (the test bed with exact ground truth) and its tools.
add_library(handrig_synth STATIC
  hand_params.cpp
  generator_options.cpp
  skeleton.cpp
  hand_sdf.cpp
  mc_table.cpp
  sparse_marching_cubes.cpp
  scan_noise.cpp
  landmark_truth.cpp
  loop_subdivision.cpp
  generate.cpp)
target_include_directories(handrig_synth PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_synth
  PUBLIC handrig_core handrig_kinematics glm::glm CLI11::CLI11 Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)

# Quick visual check: shaded views with the truth marked.
add_executable(synth_preview preview_main.cpp preview.cpp)
target_link_libraries(synth_preview PRIVATE handrig_synth PkgConfig::CAIRO)

# Speed against baselines measured in the same run (a table, not a timed test).
if(HANDRIG_BUILD_BENCHMARKS)
  add_executable(synth_bench bench_main.cpp)
  target_link_libraries(synth_bench PRIVATE handrig_synth)
endif()
