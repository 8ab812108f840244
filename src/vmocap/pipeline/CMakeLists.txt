vmocap_module(pipeline
  SOURCES track_pipeline.cc overlay.cc
  DEPS vmocap_trajectory vmocap_video opencv::core opencv::imgproc)
# The template tracker and the gradient refinement come from their modules when they are in the tree.
if(TARGET vmocap_track)
  target_link_libraries(vmocap_pipeline PUBLIC vmocap_track)
  target_compile_definitions(vmocap_pipeline PRIVATE VMOCAP_HAVE_TRACK)
endif()
if(TARGET vmocap_refine)
  target_link_libraries(vmocap_pipeline PUBLIC vmocap_refine)
  target_compile_definitions(vmocap_pipeline PRIVATE VMOCAP_HAVE_REFINE)
endif()
vmocap_test(pipeline_test
  SOURCES track_pipeline_test.cc overlay_test.cc
  DEPS vmocap_pipeline opencv::imgcodecs)
