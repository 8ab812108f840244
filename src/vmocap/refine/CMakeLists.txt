vmocap_module(refine
  SOURCES gradient_tracker.cc level_solver.cc limb_search.cc pixel_equations.cc
          refine_trajectory.cc
  DEPS vmocap_body vmocap_ik vmocap_image vmocap_render vmocap_video Eigen3::Eigen opencv::core)
vmocap_test(refine_test
  SOURCES gradient_tracker_test.cc refine_trajectory_test.cc
  DEPS vmocap_refine opencv::imgproc)
