vmocap_module(track
  SOURCES sad_match.cc tracked_points.cc part_templates.cc point_pass.cc pass_fusion.cc match_setup.cc
    template_tracker.cc guided_tracker.cc tracks_file.cc track_overlay.cc
  DEPS vmocap_core vmocap_image vmocap_video opencv::core opencv::imgproc nlohmann_json::nlohmann_json)
vmocap_test(track_test
  SOURCES sad_match_test.cc template_tracker_test.cc
  DEPS vmocap_track)
# `vmocap points` end to end (the CLI target is defined after the modules; both references resolve late).
vmocap_test(points_cli_test
  SOURCES points_cli_test.cc
  DEPS vmocap_track)
if(TARGET points_cli_test)
  target_compile_definitions(points_cli_test PRIVATE VMOCAP_BINARY="$<TARGET_FILE:vmocap>")
  add_dependencies(points_cli_test vmocap)
endif()
