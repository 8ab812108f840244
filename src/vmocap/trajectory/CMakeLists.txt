find_package(Ceres REQUIRED)
vmocap_module(trajectory
  SOURCES keyframe_fit.cc keyframe_costs.cc keyframe_fit3d.cc keyframe_costs3d.cc body_prior.cc
          joint_limits.cc limb_symmetry.cc interpolation.cc template_ik.cc twin_following.cc
          detector_trajectory.cc detector_landmarks.cc side_doubts.cc fit_quality.cc
  DEPS vmocap_ik Ceres::ceres)
vmocap_test(trajectory_test
  SOURCES keyframe_fit_test.cc keyframe_fit3d_test.cc template_ik_test.cc detector_trajectory_test.cc
          detector_trajectory3d_test.cc detector_landmarks_test.cc
          fit_quality_test.cc side_doubts_test.cc
  DEPS vmocap_trajectory)
