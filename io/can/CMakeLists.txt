# The CAN side: sensor wire protocol, bus capacity, candump logs, cannelloni/UDP, SocketCAN,
# and the frame-to-sample assembler.
add_library(handrig_io_can STATIC
  bus_capacity.cpp
  candump_log.cpp
  dbc.cpp
  cannelloni.cpp
  log_transport.cpp
  sample_assembler.cpp
  sensor_protocol.cpp
  socketcan_transport.cpp
  transport.cpp
  udp_transport.cpp)
handrig_target_layer(handrig_io_can io)
target_link_libraries(handrig_io_can PUBLIC handrig_core PRIVATE nlohmann_json::nlohmann_json)
