find_package(GTest REQUIRED)
include(GoogleTest)
# Tests may include anything: the source root, whatever layer the library under test is in.
include_directories(${PROJECT_SOURCE_DIR})

# handrig_test(<name> SOURCES ... LIBS ... [LABELS ...]): one GoogleTest binary; LABELS let a run
# pick or leave out groups (`ctest -LE web`: CI's sanitizer run leaves the browser tests out). Vulkan tests run with the
# Khronos validation layers (synchronization validation included) and fail on any message.
# gtest_discover_tests passes a single ENVIRONMENT entry intact (a list arrives split), so paths
# reach the tests as compile definitions instead.
function(handrig_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HANDRIG_BIN_PATH="$<TARGET_FILE:handrig>"
    HANDRIG_TEST_PIPELINE_CACHE="${CMAKE_BINARY_DIR}/test-pipeline-cache.bin"
    HANDRIG_TEST_DATA_DIR="${CMAKE_BINARY_DIR}/test-data"
    HANDRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} handrig)
  # One label per binary (gtest_discover_tests splits a list): `unit` unless given.
  set(label unit)
  if(T_LABELS)
    set(label ${T_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "HANDRIG_VALIDATION=1" LABELS ${label})
endfunction()

handrig_test(core_test SOURCES core_test.cpp LIBS handrig_core)
# The direction of the house (docs/architecture.md): no include from io/ into compute/ or back,
# none from core/ into any other folder; each offending file:line printed.
add_test(NAME include_direction COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/include_direction.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(include_direction PROPERTIES LABELS unit)
# The same direction enforced by the build (cmake/Layers.cmake): per library target below tools/,
# a file compiled with that target's flags from compile_commands.json cannot include a header of
# a folder its layer may not include, and can include one of each folder it may.
set(HANDRIG_LAYER_PROBE_core core/mesh.h)
set(HANDRIG_LAYER_PROBE_engine engine/context.h)
set(HANDRIG_LAYER_PROBE_compute compute/peaks.h)
set(HANDRIG_LAYER_PROBE_io io/report/report.h)
set(HANDRIG_LAYER_PROBE_shaders shaders/push_layout.h)
set(HANDRIG_LAYER_PROBE_tools tools/app/rig_pipeline.h)
get_property(layer_targets GLOBAL PROPERTY HANDRIG_LAYER_TARGETS)
foreach(target IN LISTS layer_targets)
  get_target_property(layer ${target} HANDRIG_LAYER)
  get_property(may GLOBAL PROPERTY HANDRIG_LAYER_FOLDERS_${layer})
  set(allowed "")
  set(forbidden "")
  foreach(folder core engine compute io shaders tools)
    if(folder IN_LIST may)
      list(APPEND allowed ${HANDRIG_LAYER_PROBE_${folder}})
    else()
      list(APPEND forbidden ${HANDRIG_LAYER_PROBE_${folder}})
    endif()
  endforeach()
  # The target's first C++ source, whose compile command the probes borrow.
  get_target_property(sources ${target} SOURCES)
  get_target_property(target_dir ${target} SOURCE_DIR)
  list(FILTER sources INCLUDE REGEX "\\.cpp$")
  list(GET sources 0 reference)
  file(RELATIVE_PATH reference ${PROJECT_SOURCE_DIR} ${target_dir}/${reference})
  add_test(NAME include_roots.${target}
           COMMAND ${CMAKE_COMMAND} -DCOMPILE_COMMANDS=${CMAKE_BINARY_DIR}/compile_commands.json
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/include_roots/${target}
                   -DTARGET=${target} -DREFERENCE=${reference} "-DALLOWED=${allowed}" "-DFORBIDDEN=${forbidden}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/include_roots.cmake)
  set_tests_properties(include_roots.${target} PROPERTIES LABELS unit)
endforeach()
add_subdirectory(shaders)
handrig_test(engine_test SOURCES engine_test.cpp LIBS handrig_engine handrig_test_shaders)
handrig_test(hand_norm_test SOURCES hand_norm_test.cpp LIBS handrig_compute)
handrig_test(profile_test SOURCES profile_test.cpp LIBS handrig_compute)
handrig_test(peaks_test SOURCES peaks_test.cpp LIBS handrig_compute)
handrig_test(merge_tree_test SOURCES merge_tree_test.cpp LIBS handrig_compute)
handrig_test(mesh_boundary_test SOURCES mesh_boundary_test.cpp LIBS handrig_compute)
handrig_test(mesh_pieces_test SOURCES mesh_pieces_test.cpp LIBS handrig_compute)
handrig_test(flat_cap_test SOURCES flat_cap_test.cpp LIBS handrig_compute handrig_synth)
# The exact MATLAB-style alpha shape (CGAL): the reference the GPU boundaries are tested against.
# Test support only, so CGAL is needed only when the tests are built; its own library because CGAL
# is slow to compile.
find_package(CGAL REQUIRED)
add_library(handrig_alpha_shape STATIC alpha_shape.cpp)
target_include_directories(handrig_alpha_shape PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_alpha_shape PRIVATE CGAL::CGAL)
handrig_test(alpha_shape_test SOURCES alpha_shape_test.cpp LIBS handrig_alpha_shape)

handrig_test(mesh_io_test SOURCES mesh_io_test.cpp LIBS handrig_io_mesh GTest::gmock)

# The libFuzzer targets, briefly (tools/fuzz.sh: its own clang build in build-fuzz, ~8 s each).
add_test(NAME fuzz_parsers COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh 8)
set_tests_properties(fuzz_parsers PROPERTIES LABELS fuzz TIMEOUT 900)
handrig_test(synth_test SOURCES synth_test.cpp LIBS handrig_synth handrig_io_report handrig_io_mesh)
handrig_test(synth_variants_test SOURCES synth_variants_test.cpp LIBS handrig_synth handrig_testkit_accuracy)
handrig_test(report_test SOURCES report_test.cpp LIBS handrig_io_report nlohmann_json::nlohmann_json)
handrig_test(keypoints_test SOURCES keypoints_test.cpp LIBS handrig_io_report nlohmann_json::nlohmann_json)

# CAN: wire protocol, transports, assembler.
handrig_test(can_protocol_test SOURCES can_protocol_test.cpp LIBS handrig_io_can)
handrig_test(can_capacity_test SOURCES can_capacity_test.cpp LIBS handrig_io_can)
handrig_test(can_candump_test SOURCES can_candump_test.cpp LIBS handrig_io_can)
handrig_test(can_cannelloni_test SOURCES can_cannelloni_test.cpp LIBS handrig_io_can)
handrig_test(can_assembler_test SOURCES can_assembler_test.cpp LIBS handrig_io_can)
handrig_test(can_udp_test SOURCES can_udp_test.cpp LIBS handrig_io_can)
handrig_test(can_socketcan_test SOURCES can_socketcan_test.cpp LIBS handrig_io_can)
# SocketCAN on a real kernel: User-Mode Linux with vcan0 and a vxcan pair (tests/uml, label
# `uml`, one guest boot of 3-8 s per test); skips with the reason where UML cannot start.
add_executable(can_uml_test can_uml_test.cpp)
target_link_libraries(can_uml_test PRIVATE handrig_rig handrig_synth handrig_io_gltf GTest::gtest GTest::gtest_main
                                           nlohmann_json::nlohmann_json)
target_include_directories(can_uml_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(can_uml_test PRIVATE
  HANDRIG_BIN_PATH="$<TARGET_FILE:handrig>"
  HANDRIG_SOCKETCAN_TEST="$<TARGET_FILE:can_socketcan_test>"
  HANDRIG_TEST_DATA_DIR="${CMAKE_BINARY_DIR}/test-data"
  HANDRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(HANDRIG_SANITIZE)
  target_compile_definitions(can_uml_test PRIVATE HANDRIG_SANITIZED=1)
endif()
add_dependencies(can_uml_test handrig can_socketcan_test)
# RUN_SERIAL: the play test compares latencies, which another guest or build beside it would skew.
gtest_discover_tests(can_uml_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS uml TIMEOUT 120 RUN_SERIAL TRUE)
# Scale-out on real schedulers (tests/scaleout, label `scaleout`): docs/batch.md's Slurm job array
# on a one-node cluster the test starts itself, and its GNU parallel command. They skip with the
# reason (exit 77) where the packages are missing; CI sets HANDRIG_REQUIRE_SCALEOUT=1 to fail
# instead. RUN_SERIAL: they print timings against one `handrig batch` and use both cores.
foreach(scaleout slurm gnu_parallel)
  add_test(NAME scaleout_${scaleout}
           COMMAND ${PROJECT_SOURCE_DIR}/tests/scaleout/${scaleout}_test.sh $<TARGET_FILE:handrig> ${PROJECT_SOURCE_DIR})
  set_tests_properties(scaleout_${scaleout} PROPERTIES LABELS scaleout TIMEOUT 180 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()
handrig_test(kinematics_test SOURCES kinematics_test.cpp LIBS handrig_kinematics)
handrig_test(can_sim_test SOURCES can_sim_test.cpp LIBS handrig_sim handrig_io_can)
handrig_test(can_cli_test SOURCES can_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(can_cli_test PRIVATE HANDRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               HANDRIG_DEFAULT_BIN="$<TARGET_FILE:handrig>")
add_dependencies(can_cli_test handrig)
handrig_test(can_garbage_test SOURCES can_garbage_test.cpp fuzz/fuzz_can_decoder.cpp LIBS handrig_io_can)
handrig_test(can_dbc_test SOURCES can_dbc_test.cpp LIBS handrig_io_can)
target_compile_definitions(can_dbc_test PRIVATE HANDRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               HANDRIG_BUILD_DIR="${CMAKE_BINARY_DIR}"
                                               HANDRIG_DEFAULT_BIN="$<TARGET_FILE:handrig>")
add_dependencies(can_dbc_test handrig)
handrig_test(landmark_finder_test SOURCES landmark_finder_test.cpp LIBS handrig_testkit_accuracy)
handrig_test(hand_boundary_test SOURCES hand_boundary_test.cpp LIBS handrig_compute handrig_alpha_shape handrig_synth)
handrig_test(cli_rig_test SOURCES cli_rig_test.cpp LIBS handrig_io_report handrig_io_gltf nlohmann_json::nlohmann_json)
handrig_test(cli_batch_test SOURCES cli_batch_test.cpp LIBS handrig_io_report handrig_io_gltf nlohmann_json::nlohmann_json)
# The application library itself (tools/app), not through the CLI.
handrig_test(app_landmark_options_test SOURCES app_landmark_options_test.cpp LIBS handrig_app)
handrig_test(app_play_session_test SOURCES app_play_session_test.cpp LIBS handrig_app handrig_rig handrig_synth nlohmann_json::nlohmann_json)

# glTF 2.0 + KHR_draco_mesh_compression hand models (io/gltf).
handrig_test(gltf_writer_test SOURCES gltf_writer_test.cpp LIBS handrig_io_gltf nlohmann_json::nlohmann_json)
handrig_test(gltf_skeleton_test SOURCES gltf_skeleton_test.cpp LIBS handrig_io_gltf nlohmann_json::nlohmann_json)
handrig_test(gltf_container_test SOURCES gltf_container_test.cpp LIBS handrig_io_gltf)
handrig_test(gltf_skin_weights_test SOURCES gltf_skin_weights_test.cpp LIBS handrig_io_gltf)
handrig_test(gltf_reader_test SOURCES gltf_reader_test.cpp LIBS handrig_io_gltf nlohmann_json::nlohmann_json)
handrig_test(gltf_inspect_test SOURCES gltf_inspect_test.cpp LIBS handrig_io_gltf nlohmann_json::nlohmann_json)
# --compression none|draco and `handrig convert` (models and takes, hostile input).
handrig_test(gltf_convert_test SOURCES gltf_convert_test.cpp LIBS handrig_io_gltf nlohmann_json::nlohmann_json)
handrig_test(bvh_take_test SOURCES bvh_take_test.cpp LIBS handrig_io_bvh handrig_io_gltf nlohmann_json::nlohmann_json)
# Blender acceptance (label `blender`: Debian's blender, installed by tools/setup.sh --with-blender; skips without).
# Its Draco model imports through tools/blender_draco (libextern_draco.so), built with it.
handrig_test(blender_test SOURCES blender_test.cpp LIBS handrig_play handrig_io_gltf nlohmann_json::nlohmann_json LABELS blender)
target_compile_definitions(blender_test PRIVATE HANDRIG_BUILD_DIR="${CMAKE_BINARY_DIR}"
                                               HANDRIG_EXTERN_DRACO="$<TARGET_FILE:handrig_blender_draco>")
add_dependencies(blender_test handrig_blender_draco)
# libextern_draco.so (tools/blender_draco), loaded by name as Blender's add-on does; corrupt streams.
handrig_test(blender_draco_test SOURCES blender_draco_test.cpp LIBS ${HANDRIG_DRACO_TARGET} ${CMAKE_DL_LIBS})
target_compile_definitions(blender_draco_test PRIVATE HANDRIG_EXTERN_DRACO="$<TARGET_FILE:handrig_blender_draco>")
add_dependencies(blender_draco_test handrig_blender_draco)
# The Python module (label `python`: tests/python, pytest against build/python and an installed
# prefix; skips, saying why, without pybind11 or pytest, fails instead under HANDRIG_REQUIRE_PYTHON=1).
set(HANDRIG_TEST_PYTHON "${Python_EXECUTABLE}")
if(NOT HANDRIG_TEST_PYTHON)
  set(HANDRIG_TEST_PYTHON python3)
endif()
add_test(NAME python_bindings
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/run_pytest.sh ${HANDRIG_TEST_PYTHON} ${CMAKE_BINARY_DIR}/python
                 $<TARGET_FILE:handrig> ${CMAKE_BINARY_DIR})
set_tests_properties(python_bindings PROPERTIES LABELS python SKIP_RETURN_CODE 77
                     ENVIRONMENT "HANDRIG_VALIDATION=1;HANDRIG_PIPELINE_CACHE=${CMAKE_BINARY_DIR}/test-pipeline-cache.bin")
# Client acceptance (tests/web: npm tools + Debian's Chromium, installed by tools/setup.sh --with-web).
find_program(HANDRIG_NODE_EXECUTABLE node)
handrig_test(gltf_web_test SOURCES gltf_web_test.cpp LIBS handrig_io_gltf nlohmann_json::nlohmann_json LABELS web)
target_compile_definitions(gltf_web_test PRIVATE HANDRIG_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
                                                 HANDRIG_NODE="${HANDRIG_NODE_EXECUTABLE}")

# Personal rig: skeleton, skin weights, deformation, playback mesh (compute/rig).
handrig_test(rig_skeleton_test SOURCES rig_skeleton_test.cpp LIBS handrig_rig handrig_synth)
handrig_test(rig_weights_test SOURCES rig_weights_test.cpp LIBS handrig_rig handrig_synth)
handrig_test(rig_deformation_test SOURCES rig_deformation_test.cpp rig_deformation.cpp LIBS handrig_rig handrig_synth)
handrig_test(rig_simplify_test SOURCES rig_simplify_test.cpp rig_deformation.cpp LIBS handrig_rig handrig_synth)
handrig_test(rig_model_test SOURCES rig_model_test.cpp LIBS handrig_rig handrig_synth)

# Offscreen renderer and the paper's figures.
handrig_test(render_test SOURCES render_test.cpp LIBS handrig_engine)
handrig_test(figures_test SOURCES figures_test.cpp LIBS handrig_figures handrig_synth PkgConfig::CAIRO)

# Playback (compute/play): GPU skinning vs the CPU references, the pose solver, `handrig play`.
handrig_test(play_skin_test SOURCES play_skin_test.cpp LIBS handrig_play handrig_rig handrig_synth)
handrig_test(play_solver_test SOURCES play_solver_test.cpp LIBS handrig_play handrig_sim)
# One skeleton and frame rule: generator, rig, model, sim and the pose solver agree.
handrig_test(joint_frames_test SOURCES joint_frames_test.cpp LIBS handrig_play handrig_rig handrig_sim handrig_synth)
handrig_test(play_cli_test SOURCES play_cli_test.cpp LIBS handrig_rig handrig_synth handrig_io_gltf nlohmann_json::nlohmann_json)

# handrig serve: the HTTP server in process over loopback (index, ETag/ranges, hostile clients, live stream).
handrig_test(serve_test SOURCES serve_test.cpp LIBS handrig_serve handrig_io_gltf nlohmann_json::nlohmann_json)
handrig_test(serve_cli_test SOURCES serve_cli_test.cpp LIBS handrig_io_gltf nlohmann_json::nlohmann_json)
# The browser viewer embedded for `handrig serve` (tools/viewer): files present, imports self-contained.
handrig_test(viewer_assets_test SOURCES viewer_assets_test.cpp LIBS handrig_viewer_assets nlohmann_json::nlohmann_json)
# The served viewer in headless Chromium: live poses from sim -> serve move its bones; a take plays back.
handrig_test(serve_web_test SOURCES serve_web_test.cpp LIBS nlohmann_json::nlohmann_json LABELS web)
target_compile_definitions(serve_web_test PRIVATE HANDRIG_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
                                                  HANDRIG_NODE="${HANDRIG_NODE_EXECUTABLE}"
                                                  HANDRIG_BUILD_DIR="${CMAKE_BINARY_DIR}")

# Landmarks on the external test hands (tools/testhands): well-formed sets, stability measured;
# issue 11's targets as DISABLED_ tests until the finder meets them.
handrig_test(landmark_external_test SOURCES landmark_external_test.cpp LIBS handrig_testkit_external LABELS landmarks)
handrig_test(landmark_stages_test SOURCES landmark_stages_test.cpp LIBS handrig_compute handrig_synth LABELS landmarks)

# Issue 16's probe: hostile file names, unbounded inputs, far-future timestamps, absurd models.
handrig_test(hostile_input_test SOURCES hostile_input_test.cpp
             LIBS handrig_io_can handrig_io_gltf handrig_serve nlohmann_json::nlohmann_json)
