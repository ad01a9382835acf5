# The landmarks report JSON (rig --report, generate --truth).
add_library(handrig_io_report STATIC report.cpp)
target_include_directories(handrig_io_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(handrig_io_report PUBLIC handrig_core glm::glm PRIVATE nlohmann_json::nlohmann_json)
