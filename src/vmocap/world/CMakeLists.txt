# The tracked motion on a level floor: ground (camera pitch, roll and height), foot contacts,
# grounding and foot lock, keyframe-preserving smoothing.
vmocap_module(world
  SOURCES ground.cc contacts.cc foot_lock.cc smoothing.cc world_motion.cc
  DEPS vmocap_body vmocap_core)
vmocap_test(world_test
  SOURCES ground_test.cc contacts_test.cc foot_lock_test.cc smoothing_test.cc world_motion_test.cc
  DEPS vmocap_world vmocap_synth)
