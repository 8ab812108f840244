# The BVH file format and BVH import onto the body model.
vmocap_module(bvh
  SOURCES bvh_file.cc skeleton_match.cc bvh_import.cc
  DEPS vmocap_body)
vmocap_test(bvh_test
  SOURCES bvh_file_test.cc bvh_import_test.cc
  DEPS vmocap_bvh)
