# libextern_draco.so: the Draco decoder Blender's glTF add-on loads (extern_draco.h), which no
# Debian package ships. Blender finds it through BLENDER_EXTERN_DRACO_LIBRARY_PATH=<this file>.
add_library(handrig_blender_draco SHARED decoder.cpp encoder.cpp)
set_target_properties(handrig_blender_draco PROPERTIES OUTPUT_NAME extern_draco CXX_VISIBILITY_PRESET hidden
                                                       VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(handrig_blender_draco PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_blender_draco PRIVATE ${HANDRIG_DRACO_TARGET})
