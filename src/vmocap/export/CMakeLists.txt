# The files vmocap writes for other programs and for people: BVH, tracks.json and the overlay videos.
vmocap_module(export
  SOURCES tracks_file.cc track_overlay.cc model_overlay.cc
  DEPS vmocap_bvh vmocap_track vmocap_video vmocap_body vmocap_core opencv::core opencv::imgproc
       nlohmann_json::nlohmann_json)
vmocap_test(export_test
  SOURCES tracks_file_test.cc model_overlay_test.cc
  DEPS vmocap_export opencv::imgcodecs)
