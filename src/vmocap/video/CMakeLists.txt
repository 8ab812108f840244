vmocap_module(video
  SOURCES video_io.cc
  DEPS vmocap_core opencv::core opencv::videoio)
vmocap_test(video_test
  SOURCES video_io_test.cc
  DEPS vmocap_video)
