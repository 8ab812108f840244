# Property test of the input parsers (keys.json, truth/result JSON, BVH) on random mutations of the
# shared files; VMOCAP_FUZZ_ITERATIONS makes a longer run (docs/experiments/reliability.md).
vmocap_test(parser_fuzz_test
  SOURCES parser_fuzz_test.cc
  DEPS vmocap_core vmocap_bvh)
