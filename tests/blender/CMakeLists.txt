# blender_import_test: Blender's BVH importer must read vmocap's export with vmocap's joint positions.
# Optional: skipped (exit 77) where /usr/bin/blender is absent; CI does not install Blender.
add_executable(bvh_blender_fixture write_blender_fixture.cc)
target_link_libraries(bvh_blender_fixture PRIVATE vmocap_export vmocap_gltf nlohmann_json::nlohmann_json)
add_test(NAME blender_import_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_blender_test.sh $<TARGET_FILE:bvh_blender_fixture>
          ${CMAKE_CURRENT_SOURCE_DIR}/check_bvh.py ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(blender_import_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# blender_gltf_test: Blender's glTF importer must read vmocap's .glb as a skinned mesh on an armature
# with vmocap's joint positions (check_gltf.py).
add_test(NAME blender_gltf_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_blender_test.sh $<TARGET_FILE:bvh_blender_fixture>
          ${CMAKE_CURRENT_SOURCE_DIR}/check_gltf.py ${CMAKE_CURRENT_BINARY_DIR} glb)
set_tests_properties(blender_gltf_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
