vmocap_module(render
  SOURCES part_shape.cc rasterizer.cc
  DEPS vmocap_body opencv::core)
vmocap_test(render_test
  SOURCES rasterizer_test.cc
  DEPS vmocap_render)
