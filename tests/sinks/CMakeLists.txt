# Sink tests: encoders, decoders, UDP sender/receiver, CSV/FAP writers, and third-party
# clients on loopback (oscdump from liblo-tools, `myoface receive`).
# Debian's oscpack, test-only and optional: an independent check of our OSC codec's bytes
# (osc_codec_test.cpp; skipped where its osc::int32 is 8 bytes, i.e. Debian arm64).
find_library(SINKS_TEST_OSCPACK oscpack)
find_path(SINKS_TEST_OSCPACK_INCLUDE oscpack/osc/OscOutboundPacketStream.h)
find_program(OSCDUMP_EXECUTABLE oscdump)

add_library(myoface_sinks_test_util STATIC sink_test_util.cpp)
target_include_directories(myoface_sinks_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(myoface_sinks_test_util PUBLIC myoface_platform_sinks PRIVATE myoface_warnings)

set(SINK_TEST_LIBS myoface_platform_sinks myoface_sinks_test_util myoface_test_alloc)
myoface_add_test(test_sinks_encoders encoders_test.cpp LIBS ${SINK_TEST_LIBS} LABELS unit sinks)
myoface_add_test(test_sinks_retarget retarget_test.cpp LIBS ${SINK_TEST_LIBS} LABELS unit sinks)
myoface_add_test(test_sinks_oscdump oscdump_test.cpp LIBS ${SINK_TEST_LIBS} LABELS integration sinks)
if(OSCDUMP_EXECUTABLE)
  target_compile_definitions(test_sinks_oscdump PRIVATE MYOFACE_OSCDUMP="${OSCDUMP_EXECUTABLE}")
endif()
myoface_add_test(test_sinks_openseeface openseeface_test.cpp LIBS ${SINK_TEST_LIBS} LABELS unit sinks)
myoface_add_test(test_sinks_udp udp_sender_test.cpp LIBS ${SINK_TEST_LIBS} LABELS unit sinks)
myoface_add_test(test_sinks_decoders decoders_test.cpp LIBS ${SINK_TEST_LIBS} LABELS unit sinks)
# The codec is internal to platform/sinks; its tests and the decoder tests' datagram
# builder use it directly.
target_include_directories(test_sinks_decoders PRIVATE ${PROJECT_SOURCE_DIR}/platform/sinks)
myoface_add_test(test_sinks_osc osc_codec_test.cpp LIBS ${SINK_TEST_LIBS} LABELS unit sinks)
target_include_directories(test_sinks_osc PRIVATE ${PROJECT_SOURCE_DIR}/platform/sinks)
if(SINKS_TEST_OSCPACK AND SINKS_TEST_OSCPACK_INCLUDE)
  target_compile_definitions(test_sinks_osc PRIVATE MYOFACE_TEST_WITH_OSCPACK=1)
  target_include_directories(test_sinks_osc SYSTEM PRIVATE ${SINKS_TEST_OSCPACK_INCLUDE})
  target_link_libraries(test_sinks_osc PRIVATE ${SINKS_TEST_OSCPACK})
endif()
myoface_add_test(test_sinks_records records_test.cpp LIBS ${SINK_TEST_LIBS} LABELS unit sinks)
# The landmark CSV round trip reads back with the platform input's LandmarkCsvSource.
target_link_libraries(test_sinks_records PRIVATE myoface_platform_input)
myoface_add_test(test_sinks_receive_cli receive_cli_test.cpp LIBS ${SINK_TEST_LIBS} LABELS integration sinks)
if(TARGET myoface)
  target_compile_definitions(test_sinks_receive_cli PRIVATE MYOFACE_CLI="${MYOFACE_CLI_UNDER_TEST}")
  add_dependencies(test_sinks_receive_cli myoface)
endif()

if(MYOFACE_BUILD_BENCHMARKS)
  add_executable(bench_sinks bench_sinks.cpp)
  target_link_libraries(bench_sinks PRIVATE myoface_platform_sinks myoface_sinks_test_util benchmark::benchmark
                        myoface_warnings)
endif()

# What real receivers read: our packets decoded by test decoders written from the
# receivers' own reading code (OpenSeeFace's OpenSee.cs / OpenSeeIKTarget.cs /
# OpenSeeVRMDriver.cs, EVMC4U's ExternalReceiver.cs), on faces posed on the default rig.
if(TARGET myoface_rigc)
  myoface_add_test(test_sinks_receivers openseeface_receiver_test.cpp ifacialmocap_receiver_test.cpp
                   LIBS ${SINK_TEST_LIBS} myoface_rigc myoface_runtime LABELS unit sinks)
  # The VMC decoder parses OSC with Debian's oscpack (an OSC parser that is not ours).
  if(SINKS_TEST_OSCPACK AND SINKS_TEST_OSCPACK_INCLUDE)
    myoface_add_test(test_sinks_vmc_receiver vmc_receiver_test.cpp
                     LIBS ${SINK_TEST_LIBS} myoface_rigc myoface_runtime LABELS unit sinks)
    target_include_directories(test_sinks_vmc_receiver SYSTEM PRIVATE ${SINKS_TEST_OSCPACK_INCLUDE})
    target_link_libraries(test_sinks_vmc_receiver PRIVATE ${SINKS_TEST_OSCPACK})
  endif()
endif()
