# vmocap_module(NAME SOURCES ... DEPS ...): one static library per module, target vmocap_NAME,
# headers included as "vmocap/NAME/x.h".
function(vmocap_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(vmocap_${name} STATIC ${ARG_SOURCES})
  target_include_directories(vmocap_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(vmocap_${name} PUBLIC ${ARG_DEPS})
endfunction()

# vmocap_test(NAME SOURCES ... DEPS ...): a GoogleTest binary registered with CTest.
# Tests find ../shared/data through VMOCAP_SHARED_DIR and skip with a message when it is absent.
function(vmocap_test name)
  if(NOT VMOCAP_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    VMOCAP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    VMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
