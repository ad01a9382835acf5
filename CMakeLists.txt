cmake_minimum_required(VERSION 3.25)
project(handrig VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HANDRIG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HANDRIG_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(HANDRIG_BUILD_TESTS "Build the test suite" ON)
option(HANDRIG_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(HANDRIG_BUILD_PYTHON "Build the Python module (tools/python) where pybind11 is found" ON)

if(HANDRIG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_program(GLSLANG_VALIDATOR NAMES glslangValidator glslang REQUIRED)
find_package(glm REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(draco REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# The Python module (tools/python): Debian's pybind11 (python3-pybind11) and NumPy are installed
# for Debian's /usr/bin/python3, which a pyenv or venv python3 earlier on PATH may not see; pass
# -DPython_EXECUTABLE=... for another. Not under the sanitizers (a Python process does not load
# the ASan runtime first) nor in the fuzzers' build (tools/fuzz.sh), which need no module.
if(HANDRIG_BUILD_PYTHON AND NOT HANDRIG_SANITIZE AND NOT HANDRIG_FUZZ)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    # The module is a shared object, so the static libraries it links must be position-independent.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    set(HANDRIG_PYTHON ON)
  else()
    message(STATUS "handrig: no pybind11 for ${Python_EXECUTABLE} (apt install python3-pybind11): the Python module is not built")
  endif()
endif()

# Debian's draco package exports plain "draco::draco"; its scene headers need Eigen.
if(TARGET draco::draco)
  set(HANDRIG_DRACO_TARGET draco::draco)
else()
  set(HANDRIG_DRACO_TARGET draco)
endif()

# Each lower folder's include root (cmake/Layers.cmake): the compiler, not only a test, refuses
# an include against the direction.
include(Layers)

# core first: the shared vocabulary and helpers every other folder may use (it uses none of them).
add_subdirectory(core)
add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(compute)
add_subdirectory(io)
add_subdirectory(tools)
if(HANDRIG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# libFuzzer targets: only with HANDRIG_FUZZ=ON and clang (tools/fuzz.sh sets both up).
if(HANDRIG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HANDRIG_FUZZ=ON needs clang (libFuzzer): configure with CC=clang CXX=clang++, or run tools/fuzz.sh")
  endif()
  add_subdirectory(tests/fuzz)
endif()
