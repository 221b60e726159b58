# myoface_platform_sinks: OSC/UDP encoders and sender, decoders, CSV and FAP writers.
# OSC is our own bounds-checked OSC 1.0 codec (osc_writer, osc_reader): Debian 12's
# liboscpack1 is built with an 8-byte osc::int32 on arm64 and aborts there.

add_library(myoface_platform_sinks
  protocol.cpp
  osc_writer.cpp
  osc_reader.cpp
  frame_encoder.cpp
  myoface_encoder.cpp
  retarget.cpp
  vmc_encoder.cpp
  openseeface_packet.cpp
  openseeface_encoder.cpp
  ifacialmocap_encoder.cpp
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
target_link_libraries(myoface_platform_sinks
  PUBLIC myoface_runtime
  PRIVATE myoface_warnings)
install(TARGETS myoface_platform_sinks EXPORT myofaceTargets)
