# CLI contract tests (exit codes and messages), run against the built vmocap binary.
add_test(NAME cli_contract COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:vmocap>)
set_tests_properties(cli_contract PROPERTIES ENVIRONMENT "VMOCAP_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
