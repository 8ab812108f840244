vmocap_module(video SOURCES image_sequence.cc keyframe_sweep.cc video_io.cc DEPS vmocap_core
                  opencv::core opencv::imgcodecs opencv::videoio)
    vmocap_test(video_test SOURCES keyframe_sweep_test.cc video_io_test.cc DEPS vmocap_video)
