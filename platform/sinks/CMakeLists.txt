# myoface_platform_sinks: OSC/UDP encoders (oscpack) and sender, decoders, CSV and FAP
# writers. oscpack stays private: the public headers include only the standard library
# and solver/ headers.
find_library(OSCPACK_LIBRARY oscpack REQUIRED)
find_path(OSCPACK_INCLUDE_DIR oscpack/osc/OscOutboundPacketStream.h REQUIRED)

add_library(myoface_platform_sinks
  protocol.cpp
  stream_frame.cpp
  frame_encoder.cpp
  myoface_encoder.cpp
  vmc_encoder.cpp
  openseeface_packet.cpp
  openseeface_encoder.cpp
  send_stats.cpp
  udp_sender.cpp
  udp_receiver.cpp
  udp_stream_sink.cpp
  myoface_decoder.cpp
  vmc_decoder.cpp
  record_file.cpp
  csv_record_writer.cpp
  landmark_csv_writer.cpp
  fap_writer.cpp
)
add_library(myoface::platform_sinks ALIAS myoface_platform_sinks)
target_include_directories(myoface_platform_sinks PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(myoface_platform_sinks SYSTEM PRIVATE ${OSCPACK_INCLUDE_DIR})
target_link_libraries(myoface_platform_sinks
  PUBLIC myoface_solver
  PRIVATE ${OSCPACK_LIBRARY} myoface_warnings)
install(TARGETS myoface_platform_sinks EXPORT myofaceTargets)
