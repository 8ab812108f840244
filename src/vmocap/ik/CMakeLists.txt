vmocap_module(ik
  SOURCES two_link_ik.cc dls_ik.cc
  DEPS vmocap_body)
vmocap_test(ik_test
  SOURCES two_link_ik_test.cc dls_ik_test.cc
  DEPS vmocap_ik)
