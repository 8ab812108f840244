vmocap_module(track
  SOURCES sad_match.cc tracked_points.cc part_templates.cc point_pass.cc pass_fusion.cc match_setup.cc
    template_tracker.cc guided_tracker.cc
  DEPS vmocap_core vmocap_image vmocap_video opencv::core opencv::imgproc)
vmocap_test(track_test
  SOURCES sad_match_test.cc template_tracker_test.cc
  DEPS vmocap_track)
# `vmocap points` end to end (the CLI target and vmocap_export, which reads its tracks.json, are defined
# after this module; the references resolve late).
vmocap_test(points_cli_test
  SOURCES points_cli_test.cc
  DEPS vmocap_export)
if(TARGET points_cli_test)
  target_compile_definitions(points_cli_test PRIVATE VMOCAP_BINARY="$<TARGET_FILE:vmocap>")
  add_dependencies(points_cli_test vmocap)
endif()
