vmocap_module(track
  SOURCES sad_match.cc template_tracker.cc tracks_file.cc track_overlay.cc track_accuracy.cc
  DEPS vmocap_core vmocap_image vmocap_video opencv::core opencv::imgproc nlohmann_json::nlohmann_json)
vmocap_test(track_test
  SOURCES sad_match_test.cc template_tracker_test.cc
  DEPS vmocap_track)
