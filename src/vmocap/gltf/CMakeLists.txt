# glTF 2.0 binary export (tinygltf): the skinned mannequin, the skeleton and the animation.
vmocap_module(gltf
  SOURCES gltf_export.cc mannequin.cc
  DEPS vmocap_export vmocap_render vmocap_body vmocap_core TinyGLTF::TinyGLTF)
vmocap_test(gltf_test
  SOURCES gltf_export_test.cc
  DEPS vmocap_gltf)
