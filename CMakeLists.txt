cmake_minimum_required(VERSION 3.22)
project(codedvo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# LLVM's linker where Debian's lld is installed (scripts/setup installs it): it links the large
# test binaries about five times faster than ld.bfd, which CI's 2 cores notice. -DCODEDVO_LLD=OFF
# keeps the compiler's default linker.
option(CODEDVO_LLD "Link with ld.lld when it is installed" ON)
find_program(CODEDVO_LLD_PROGRAM ld.lld)
if(CODEDVO_LLD AND CODEDVO_LLD_PROGRAM)
  add_link_options(-fuse-ld=lld)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(CodedvoDependencies)
include(CodedvoTarget)
include(CodedvoFuzz)

# The shared reference data and scenes live beside the checkout (../shared).
set(CODEDVO_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Shared reference data")

enable_testing()

# Layering (see README): every module may use core; only renderer uses scenes; only apps uses
# the other modules. Stages talk through files.
add_subdirectory(core)
add_subdirectory(optics)
add_subdirectory(scenes)
add_subdirectory(renderer)
add_subdirectory(evaluator)
add_subdirectory(odometry)
add_subdirectory(apps)
add_subdirectory(tests)
add_subdirectory(bench)
if(CODEDVO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
