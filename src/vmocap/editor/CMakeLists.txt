# The keyframe editor (issue #6): an HTTP server over one video and its keys.json, serving the page in
# web/ embedded into the binary at build time (no source tree needed at run time).
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its pkg-config flags carry the feature macros
# (CPPHTTPLIB_OPENSSL_SUPPORT, ...) that the header's class layout must agree on.
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

file(GLOB VMOCAP_WEB_FILES LIST_DIRECTORIES false CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/*
     ${PROJECT_SOURCE_DIR}/web/js/*)
set(VMOCAP_WEB_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
add_custom_command(
  OUTPUT ${VMOCAP_WEB_ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${PROJECT_SOURCE_DIR}/web -DOUTPUT=${VMOCAP_WEB_ASSETS_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${VMOCAP_WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding web/ into the editor"
  VERBATIM)

vmocap_module(editor
  SOURCES auto_pose.cc editor_server.cc frame_cache.cc keys_store.cc model_overlay.cc track_job.cc
          ${VMOCAP_WEB_ASSETS_CC}
  DEPS vmocap_core vmocap_video vmocap_body vmocap_detect vmocap_eval vmocap_pipeline opencv::core opencv::imgcodecs nlohmann_json::nlohmann_json
       PkgConfig::CPPHTTPLIB Threads::Threads)

# The 3D view's three.js: web/package.json's npm package, installed by vmocap.sh (npm ci in web/).
target_compile_definitions(vmocap_editor PRIVATE
  VMOCAP_THREE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/web/node_modules/three")

vmocap_test(editor_test
  SOURCES auto_pose_test.cc editor_server_test.cc editor_limits_test.cc model_overlay_test.cc track_job_test.cc
  DEPS vmocap_editor opencv::imgcodecs)

# End-to-end test in a real headless browser (tests/e2e): Debian's chromium driven by playwright-core.
# The script exits 77 (skipped) when node or /usr/bin/chromium is absent.
if(VMOCAP_BUILD_TESTS)
  add_test(NAME editor_e2e
    COMMAND ${PROJECT_SOURCE_DIR}/tests/e2e/run_e2e.sh $<TARGET_FILE:vmocap> ${CMAKE_CURRENT_BINARY_DIR}/e2e)
  set_tests_properties(editor_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS e2e)
  # Unit tests of the page's DOM-free modules (web/js: trajectory, keys, geometry, state store) with
  # node's own test runner, no npm packages; skipped when node is absent.
  find_program(VMOCAP_NODE node)
  if(VMOCAP_NODE)
    add_test(NAME editor_web_unit COMMAND ${VMOCAP_NODE} --test ${PROJECT_SOURCE_DIR}/tests/web)
  else()
    add_test(NAME editor_web_unit COMMAND sh -c "echo 'SKIP: node is not installed'; exit 77")
  endif()
  set_tests_properties(editor_web_unit PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endif()
