vmocap_module(core
  SOURCES camera.cc error.cc files.cc json_fields.cc keys_file.cc landmarks.cc motion_files.cc
          output_files.cc parallel.cc
          progress.cc
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
vmocap_test(core_test
  SOURCES camera_test.cc gaps_test.cc json_fields_test.cc landmarks_test.cc motion_files_test.cc
          output_files_test.cc parallel_test.cc progress_test.cc
  DEPS vmocap_core)
