vmocap_module(eval
  SOURCES evaluation.cc
  DEPS vmocap_core)
vmocap_test(eval_test
  SOURCES evaluation_test.cc
  DEPS vmocap_eval)
