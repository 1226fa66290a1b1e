# -DCODEDVO_FUZZ=ON: builds everything with AddressSanitizer and UndefinedBehaviorSanitizer (no
# recovery), the libraries also instrumented for libFuzzer's coverage, and adds the fuzz targets
# of tests/fuzz. The tests and the CLI link the sanitizers only (make test-sanitize runs them),
# the fuzz targets also libFuzzer (make fuzz). Needs clang (Debian's clang and libclang-rt-dev);
# use a build folder of its own (build-sanitize).
option(CODEDVO_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(CODEDVO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CODEDVO_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
