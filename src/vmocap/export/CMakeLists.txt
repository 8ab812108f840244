# The files vmocap writes for other programs and for people: BVH, tracks.json and the overlay videos.
vmocap_module(export
  SOURCES export_rig.cc bvh_export.cc csv_export.cc tracks_file.cc track_overlay.cc model_overlay.cc
  DEPS vmocap_bvh vmocap_track vmocap_video vmocap_body vmocap_core opencv::core opencv::imgproc
       nlohmann_json::nlohmann_json)
vmocap_test(export_test
  SOURCES bvh_export_test.cc csv_export_test.cc tracks_file_test.cc model_overlay_test.cc
  DEPS vmocap_export opencv::imgcodecs)
# The optional Blender cross-check of the BVH export (skips where /usr/bin/blender is absent).
if(VMOCAP_BUILD_TESTS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/blender ${CMAKE_CURRENT_BINARY_DIR}/blender)
endif()
