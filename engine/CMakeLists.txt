# The Vulkan runtime: instance/device, buffers, compute pipelines, command sequences, timers.
add_library(handrig_engine STATIC
  context.cpp
  buffer.cpp
  pipeline.cpp
  sequence.cpp
  command_buffer.cpp
  offscreen_renderer.cpp
  sanitizer_support.cpp)
handrig_target_layer(handrig_engine engine)
target_link_libraries(handrig_engine PUBLIC Vulkan::Vulkan spdlog::spdlog handrig_core)
# The offscreen renderer embeds its shaders and uses GLM for cameras.
target_link_libraries(handrig_engine PUBLIC handrig_shaders glm::glm)
if(HANDRIG_SANITIZE)
  target_compile_definitions(handrig_engine PRIVATE HANDRIG_SANITIZE=1)
endif()
