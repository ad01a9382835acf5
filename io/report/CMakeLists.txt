# The landmarks report JSON (rig --report, generate --truth).
add_library(handrig_io_report STATIC report.cpp)
handrig_target_layer(handrig_io_report io)
target_link_libraries(handrig_io_report PUBLIC handrig_core glm::glm PRIVATE nlohmann_json::nlohmann_json)
