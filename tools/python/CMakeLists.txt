# The Python module `handrig` (pybind11), built into build/python/ so that PYTHONPATH=build/python
# imports it; `cmake --install build --prefix P` puts it in P/${HANDRIG_PYTHON_INSTALL_DIR}.
# NO_EXTRAS: no LTO or strip (a serial LTO link of the whole module for little gain).
pybind11_add_module(handrig_python MODULE NO_EXTRAS handrig_module.cpp)
set_target_properties(handrig_python PROPERTIES OUTPUT_NAME handrig LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(handrig_python PRIVATE handrig_app handrig_io_report spdlog::spdlog glm::glm)
target_compile_definitions(handrig_python PRIVATE HANDRIG_VERSION="${PROJECT_VERSION}")
# pip's layout under a prefix: for ~/.local it is Python's user site, on sys.path with no variable.
set(HANDRIG_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install` puts the Python module, relative to the prefix")
install(TARGETS handrig_python LIBRARY DESTINATION ${HANDRIG_PYTHON_INSTALL_DIR} COMPONENT python)
