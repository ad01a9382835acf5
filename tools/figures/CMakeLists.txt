# The paper's figures from real data (PNG): plots with cairo, mesh views with the engine's
# offscreen renderer or the CPU rasteriser.
add_library(handrig_figures STATIC
  figures.cpp
  hand_boundary_figure.cpp
  finger_boundary_figure.cpp
  mesh_view_figures.cpp
  plot.cpp
  png_file.cpp
  cpu_rasteriser.cpp)
target_include_directories(handrig_figures PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_figures PUBLIC handrig_core handrig_compute handrig_engine glm::glm
                      PRIVATE PkgConfig::CAIRO spdlog::spdlog)

# paper_figures SCAN -o DIR: finds the landmarks and draws the figures (until `handrig rig
# --figures` calls WriteFigures itself).
add_executable(paper_figures figures_main.cpp)
target_link_libraries(paper_figures PRIVATE handrig_figures handrig_io_mesh CLI11::CLI11 spdlog::spdlog)

# Renderer frame cost against same-run baselines (a table, not a timed test).
if(HANDRIG_BUILD_BENCHMARKS)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE handrig_figures handrig_synth)
endif()
