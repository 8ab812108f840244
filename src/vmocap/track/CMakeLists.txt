vmocap_module(track
  SOURCES sad_match.cc template_tracker.cc track_accuracy.cc
  DEPS vmocap_core vmocap_image vmocap_video opencv::core opencv::imgproc)
vmocap_test(track_test
  SOURCES sad_match_test.cc template_tracker_test.cc
  DEPS vmocap_track)
# The accuracy test renders its clip with the synth module (a test-only dependency).
if(TARGET vmocap_synth)
  vmocap_test(track_accuracy_test
    SOURCES track_accuracy_test.cc
    DEPS vmocap_track vmocap_synth)
endif()
# `vmocap points` end to end (the CLI target and vmocap_export, which reads its tracks.json, are defined
# after this module; the references resolve late).
vmocap_test(points_cli_test
  SOURCES points_cli_test.cc
  DEPS vmocap_export)
if(TARGET points_cli_test)
  target_compile_definitions(points_cli_test PRIVATE VMOCAP_BINARY="$<TARGET_FILE:vmocap>")
  add_dependencies(points_cli_test vmocap)
endif()
