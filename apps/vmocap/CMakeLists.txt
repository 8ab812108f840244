# The vmocap CLI: one file per subcommand (*_command.cc), each registering itself.
file(GLOB VMOCAP_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cc)
add_executable(vmocap main.cc experiment.cc ${VMOCAP_COMMAND_SOURCES})
# Every module library the commands use; a module that is not there yet is skipped.
foreach(module core video image body render bvh synth track ik trajectory refine export pipeline eval editor)
  if(TARGET vmocap_${module})
    target_link_libraries(vmocap PRIVATE vmocap_${module})
  endif()
endforeach()
# experiment.cc writes overlay strips as PNG.
target_link_libraries(vmocap PRIVATE CLI11::CLI11 opencv::imgcodecs opencv::imgproc)
