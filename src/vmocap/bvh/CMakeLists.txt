vmocap_module(bvh
  SOURCES bvh_file.cc bvh_import.cc
  DEPS vmocap_body)
vmocap_test(bvh_test
  SOURCES bvh_file_test.cc bvh_import_test.cc
  DEPS vmocap_bvh)
# The optional Blender cross-check (skips where /usr/bin/blender is absent).
if(VMOCAP_BUILD_TESTS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/blender ${CMAKE_CURRENT_BINARY_DIR}/blender)
endif()
