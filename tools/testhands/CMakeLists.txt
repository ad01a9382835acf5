# Test hands from sources other than the generator (tools/synth): MakeHuman's base human
# (Debian's assimp-testmodels), IWER's WebXR hand poses (npm iwer) and the WebXR Input
# Profiles' generic hand (npm @webxr-input-profiles/assets, committed). See tools/testhands/README.md.
add_library(handrig_testhands STATIC
  mesh_edit.cpp
  surface_tips.cpp
  makehuman_hand.cpp
  iwer_hand.cpp
  webxr_hand.cpp
  test_hand_sets.cpp)
target_include_directories(handrig_testhands PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_testhands
  PUBLIC handrig_synth handrig_io_mesh glm::glm
  PRIVATE handrig_io_gltf
  PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)

# MakeHuman's body as OBJ, exported once at build time by assimp (assimp-utils); the path is
# compiled in. Without the package the MakeHuman set reports that it is missing.
set(HANDRIG_MAKEHUMAN_ZAE /usr/share/assimp/models/Collada/human.zae)
set(HANDRIG_MAKEHUMAN_OBJ ${CMAKE_BINARY_DIR}/test-data/makehuman/human.obj)
find_program(HANDRIG_ASSIMP_EXECUTABLE assimp)
if(HANDRIG_ASSIMP_EXECUTABLE AND EXISTS ${HANDRIG_MAKEHUMAN_ZAE})
  add_custom_command(OUTPUT ${HANDRIG_MAKEHUMAN_OBJ}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/test-data/makehuman
    COMMAND ${HANDRIG_ASSIMP_EXECUTABLE} export ${HANDRIG_MAKEHUMAN_ZAE} ${HANDRIG_MAKEHUMAN_OBJ} > /dev/null
    DEPENDS ${HANDRIG_MAKEHUMAN_ZAE}
    COMMENT "assimp export: MakeHuman's base human -> OBJ")
  add_custom_target(handrig_makehuman_obj ALL DEPENDS ${HANDRIG_MAKEHUMAN_OBJ})
  add_dependencies(handrig_testhands handrig_makehuman_obj)
else()
  message(STATUS "testhands: no assimp or no ${HANDRIG_MAKEHUMAN_ZAE} (tools/setup.sh installs assimp-utils and assimp-testmodels): the MakeHuman set is unavailable")
endif()
target_compile_definitions(handrig_testhands PRIVATE
  HANDRIG_MAKEHUMAN_OBJ="${HANDRIG_MAKEHUMAN_OBJ}"
  HANDRIG_IWER_POSES="${CMAKE_CURRENT_SOURCE_DIR}/iwer/iwer_hand_poses.json"
  HANDRIG_WEBXR_HAND_DIR="${CMAKE_CURRENT_SOURCE_DIR}/webxr_generic_hand")

# Writes the sets as PLY/OBJ/STL with their truth (JSON).
add_executable(testhands testhands_main.cpp)
target_link_libraries(testhands PRIVATE handrig_testhands handrig_io_mesh CLI11::CLI11 nlohmann_json::nlohmann_json)
