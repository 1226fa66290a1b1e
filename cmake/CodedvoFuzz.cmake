# -DCODEDVO_FUZZ=ON: instruments every library for libFuzzer (coverage) with AddressSanitizer and
# UndefinedBehaviorSanitizer, and adds the fuzz targets of tests/fuzz. Needs clang (Debian's
# clang and libclang-rt-dev); use a build folder of its own (make fuzz: build-fuzz).
option(CODEDVO_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(CODEDVO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CODEDVO_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
