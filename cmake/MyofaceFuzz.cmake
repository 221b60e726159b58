# MYOFACE_FUZZ: build the libFuzzer targets of tests/fuzz (clang only). Everything in the
# build is instrumented for coverage and AddressSanitizer + UBSan, so the fuzzers see
# into the parsers' libraries; the fuzz executables themselves link -fsanitize=fuzzer.
if(MYOFACE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MYOFACE_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(MYOFACE_SANITIZE)
    message(FATAL_ERROR "MYOFACE_FUZZ already enables ASan + UBSan: leave MYOFACE_SANITIZE off")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
