# The learned 2D pose detector (issue 21): MediaPipe Pose run in headless chromium over a video's
# frames (vmocap detect), and detections.json. The page and the npm package stay in the source
# tree's detect/ folder (npm ci there), found at run time through VMOCAP_DETECT_ASSETS_DIR.
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its pkg-config flags carry the feature macros that the
# header's class layout must agree on (as in src/vmocap/editor).
pkg_check_modules(VMOCAP_DETECT_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

vmocap_module(detect
  SOURCES browser.cc detections.cc pose_detector.cc
  DEPS vmocap_core vmocap_video opencv::core opencv::imgproc nlohmann_json::nlohmann_json
       PkgConfig::VMOCAP_DETECT_HTTPLIB Threads::Threads)
target_compile_definitions(vmocap_detect PRIVATE
  VMOCAP_DETECT_ASSETS_DIR="${PROJECT_SOURCE_DIR}/detect")

vmocap_test(detect_test
  SOURCES detections_test.cc browser_test.cc
  DEPS vmocap_detect)

if(VMOCAP_BUILD_TESTS)
  # vmocap detect end to end on a short clip with the lite model; exits 77 (skipped) when chromium,
  # node or the npm package is absent.
  add_test(NAME detect_e2e
    COMMAND ${PROJECT_SOURCE_DIR}/tests/detect/run_detect_test.sh $<TARGET_FILE:vmocap>
            ${CMAKE_CURRENT_BINARY_DIR}/detect_e2e)
  set_tests_properties(detect_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS e2e
    ENVIRONMENT "VMOCAP_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
  # The command's bad-input errors (exit 2, the message names the option or file); needs no browser.
  add_test(NAME detect_cli
    COMMAND ${PROJECT_SOURCE_DIR}/tests/detect/detect_cli_test.sh $<TARGET_FILE:vmocap>
            ${CMAKE_CURRENT_BINARY_DIR}/detect_cli)
  set_tests_properties(detect_cli PROPERTIES TIMEOUT 120)
endif()
