# The direction of the house (docs/architecture.md), enforced by the compiler: a library in a
# lower folder does not get the source root as its include path but its layer's include root,
# <build>/include/<layer>/, which holds one symlink per folder the layer may include
# (<build>/include/compute/{core,engine,compute,shaders} -> the source folders). Includes are
# written from the source root ("core/mesh.h", "compute/peaks.h"), so `#include "io/..."` in
# compute/ finds no file and the build stops there. tools/ and tests/ keep the source root: they
# may include anything. tests/include_roots.cmake (ctest include_roots.*) proves it per target.

# handrig_layer(<layer> <folder>...): the include root of <layer>, with a link per <folder>.
# Made at configure time; a link is replaced only when it points elsewhere (a moved tree), and
# nothing under the root is ever removed recursively (the links point into the sources).
function(handrig_layer layer)
  set(root ${CMAKE_BINARY_DIR}/include/${layer})
  file(MAKE_DIRECTORY ${root})
  foreach(folder IN LISTS ARGN)
    set(link ${root}/${folder})
    set(target ${PROJECT_SOURCE_DIR}/${folder})
    if(NOT IS_DIRECTORY ${target})
      message(FATAL_ERROR "handrig_layer(${layer}): no folder ${target}")
    endif()
    if(IS_SYMLINK ${link})
      file(READ_SYMLINK ${link} current)
      if(NOT current STREQUAL target)
        file(REMOVE ${link})
      endif()
    elseif(EXISTS ${link})
      message(FATAL_ERROR "handrig_layer(${layer}): ${link} exists and is not a link; remove it")
    endif()
    if(NOT IS_SYMLINK ${link})
      file(CREATE_LINK ${target} ${link} SYMBOLIC)
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY HANDRIG_LAYER_FOLDERS_${layer} ${ARGN})
  set_property(GLOBAL APPEND PROPERTY HANDRIG_LAYERS ${layer})
endfunction()

# handrig_target_layer(<target> <layer>): <target> sees its layer's include root, and so does
# whatever links it (a tools/ or tests/ target adds the source root beside it).
function(handrig_target_layer target layer)
  get_property(folders GLOBAL PROPERTY HANDRIG_LAYER_FOLDERS_${layer})
  if(NOT folders)
    message(FATAL_ERROR "handrig_target_layer(${target}): no layer ${layer} (cmake/Layers.cmake)")
  endif()
  target_include_directories(${target} PUBLIC ${CMAKE_BINARY_DIR}/include/${layer})
  set_target_properties(${target} PROPERTIES HANDRIG_LAYER ${layer})
  set_property(GLOBAL APPEND PROPERTY HANDRIG_LAYER_TARGETS ${target})
endfunction()

# What each folder may include (docs/architecture.md's table). shaders/ is the GLSL and the
# push-constant headers both sides compile; the generated SPIR-V headers come from
# handrig_shaders' own include directory in the build tree.
handrig_layer(core core)
handrig_layer(engine core engine shaders)
handrig_layer(compute core engine compute shaders)
handrig_layer(io core io)
