vmocap_module(pipeline
  SOURCES track_pipeline.cc track_stages.cc
  DEPS vmocap_trajectory vmocap_track vmocap_refine vmocap_render vmocap_video vmocap_world opencv::core
       opencv::imgproc)
vmocap_test(pipeline_test
  SOURCES track_pipeline_test.cc
  DEPS vmocap_pipeline)
# Accuracy on a rendered clip with exact ground truth.
vmocap_test(pipeline_accuracy_test
  SOURCES pipeline_accuracy_test.cc
  DEPS vmocap_pipeline vmocap_synth)
