vmocap_module(body
  SOURCES body_model.cc
  DEPS vmocap_core)
vmocap_test(body_test
  SOURCES body_model_test.cc
  DEPS vmocap_body)
