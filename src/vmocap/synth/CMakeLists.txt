vmocap_module(synth
  SOURCES builtin_motions.cc figure_renderer.cc synthesize.cc
  DEPS vmocap_render vmocap_video opencv::imgproc)
# BVH motions come from the bvh module when it is part of the tree.
if(TARGET vmocap_bvh)
  target_link_libraries(vmocap_synth PUBLIC vmocap_bvh)
  target_compile_definitions(vmocap_synth PRIVATE VMOCAP_HAVE_BVH)
endif()
vmocap_test(synth_test
  SOURCES builtin_motions_test.cc figure_renderer_test.cc synthesize_test.cc
  DEPS vmocap_synth)
