# Accuracy and advice from a tracked result: motion against ground truth (evaluation), point tracks
# against ground truth (track_accuracy), and where another keyframe would help (suggest).
vmocap_module(eval
  SOURCES evaluation.cc suggest.cc track_accuracy.cc
  DEPS vmocap_core vmocap_track)
vmocap_test(eval_test
  SOURCES evaluation_test.cc suggest_test.cc
  DEPS vmocap_eval)
# The track accuracy test renders its clip with the synth module (a test-only dependency).
vmocap_test(track_accuracy_test
  SOURCES track_accuracy_test.cc
  DEPS vmocap_eval vmocap_synth)
