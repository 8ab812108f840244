vmocap_module(pipeline
  SOURCES track_pipeline.cc overlay.cc
  DEPS vmocap_trajectory vmocap_track vmocap_video opencv::core opencv::imgproc)
# The gradient refinement comes from its module when it is in the tree.
if(TARGET vmocap_refine)
  target_link_libraries(vmocap_pipeline PUBLIC vmocap_refine)
  target_compile_definitions(vmocap_pipeline PRIVATE VMOCAP_HAVE_REFINE)
endif()
vmocap_test(pipeline_test
  SOURCES track_pipeline_test.cc overlay_test.cc
  DEPS vmocap_pipeline opencv::imgcodecs)
# End-to-end accuracy on a rendered clip, where the synth module is in the tree.
if(TARGET vmocap_synth)
  vmocap_test(pipeline_accuracy_test
    SOURCES track_accuracy_test.cc
    DEPS vmocap_pipeline vmocap_synth)
endif()
