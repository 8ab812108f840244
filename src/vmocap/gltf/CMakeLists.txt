# glTF 2.0 binary export (tinygltf): the skinned mannequin, the skeleton and the animation.
vmocap_module(gltf
  SOURCES gltf_export.cc mannequin.cc
  DEPS vmocap_export vmocap_render vmocap_body vmocap_core TinyGLTF::TinyGLTF)
vmocap_test(gltf_test
  SOURCES gltf_export_test.cc
  DEPS vmocap_gltf)
# three.js's GLTFLoader in headless chromium (tests/e2e/run_gltf_e2e.sh): skipped without node 20+,
# /usr/bin/chromium or npm.
if(VMOCAP_BUILD_TESTS)
  add_test(NAME gltf_e2e
    COMMAND ${PROJECT_SOURCE_DIR}/tests/e2e/run_gltf_e2e.sh $<TARGET_FILE:bvh_blender_fixture>
            ${CMAKE_CURRENT_BINARY_DIR}/e2e)
  set_tests_properties(gltf_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS e2e)
endif()
