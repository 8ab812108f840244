# Finds the OpenCV module libraries vmocap uses (core, imgproc, imgcodecs, videoio) without OpenCV's own
# CMake config, which Debian ships only in the all-modules libopencv-dev (95 packages: Qt, VTK, MPI).
# Defines imported targets opencv::core, opencv::imgproc, opencv::imgcodecs, opencv::videoio.
find_path(OpenCVModules_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_vmocap_opencv_vars OpenCVModules_INCLUDE_DIR)
foreach(_module core imgproc imgcodecs videoio)
  find_library(OpenCVModules_${_module}_LIBRARY opencv_${_module})
  list(APPEND _vmocap_opencv_vars OpenCVModules_${_module}_LIBRARY)
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVModules REQUIRED_VARS ${_vmocap_opencv_vars})
if(OpenCVModules_FOUND)
  foreach(_module core imgproc imgcodecs videoio)
    if(NOT TARGET opencv::${_module})
      add_library(opencv::${_module} UNKNOWN IMPORTED)
      set_target_properties(opencv::${_module} PROPERTIES
        IMPORTED_LOCATION ${OpenCVModules_${_module}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${OpenCVModules_INCLUDE_DIR})
    endif()
  endforeach()
endif()
