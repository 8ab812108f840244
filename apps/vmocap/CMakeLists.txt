# The vmocap CLI: one file per subcommand (*_command.cc), each registering itself.
# The option parsers the commands share are a small library of their own, so tests can link them.
add_library(vmocap_cli_options STATIC options_parse.cc)
target_link_libraries(vmocap_cli_options PUBLIC vmocap_pipeline)
vmocap_test(cli_options_test
  SOURCES options_parse_test.cc
  DEPS vmocap_cli_options)
# Running the detector for track, edit and bench (chromium), and what the editor keeps of a run.
add_library(vmocap_cli_detect STATIC detect_run.cc)
target_link_libraries(vmocap_cli_detect PUBLIC vmocap_pipeline vmocap_detect vmocap_video)
vmocap_test(cli_detect_test
  SOURCES detect_run_test.cc
  DEPS vmocap_cli_detect)

file(GLOB VMOCAP_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cc)
add_executable(vmocap main.cc auto_pose_bench.cc experiment.cc bench_clips.cc bench_speed.cc ${VMOCAP_COMMAND_SOURCES})
target_link_libraries(vmocap PRIVATE vmocap_cli_options vmocap_cli_detect)
target_compile_definitions(vmocap PRIVATE VMOCAP_VERSION="${PROJECT_VERSION}")
# Every module library the commands use; a module that is not there yet is skipped.
foreach(module core video image body render bvh synth track ik trajectory refine export gltf pipeline eval detect editor)
  if(TARGET vmocap_${module})
    target_link_libraries(vmocap PRIVATE vmocap_${module})
  endif()
endforeach()
# experiment.cc writes overlay strips as PNG; main.cc quietens glog (Ceres' logger).
find_package(glog CONFIG REQUIRED)
target_link_libraries(vmocap PRIVATE CLI11::CLI11 glog::glog opencv::imgcodecs opencv::imgproc)
