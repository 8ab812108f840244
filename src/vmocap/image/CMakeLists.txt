vmocap_module(image
  SOURCES gray.cc pyramid.cc
  DEPS vmocap_core opencv::core opencv::imgproc)
vmocap_test(image_test
  SOURCES gray_test.cc pyramid_test.cc
  DEPS vmocap_image)
