vmocap_module(synth
  SOURCES builtin_motions.cc figure_renderer.cc synthesize.cc
  DEPS vmocap_render vmocap_video vmocap_bvh opencv::imgproc)
vmocap_test(synth_test
  SOURCES builtin_motions_test.cc figure_renderer_test.cc synthesize_test.cc
  DEPS vmocap_synth)
