# codedvo_library(NAME SOURCES ... DEPS ...): one static library per module, with the
# project's warnings. Public headers are included as "module/header.h" from the repo root.
function(codedvo_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  codedvo_warnings(${name})
endfunction()

function(codedvo_warnings name)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endfunction()

# codedvo_test(NAME SOURCES ... DEPS ...): one GoogleTest binary registered with CTest. Tests
# find ../shared and tests/ through compile definitions.
function(codedvo_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    CODEDVO_SHARED_DIR="${CODEDVO_SHARED_DIR}"
    CODEDVO_TEST_DIR="${PROJECT_SOURCE_DIR}/tests"
    CODEDVO_CLI="$<TARGET_FILE:codedvo>"
    CODEDVO_PROJECT_VERSION="${PROJECT_VERSION}")
  codedvo_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)
