// Test support for the BVH import and export tests (not part of any library): importing BVH text
// through a temporary file, the landmarks of a clip, and the BVH files of ../shared/data/bvh.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/bvh/bvh_import.h"
#include "vmocap/core/files.h"

namespace vmocap::testing {

namespace fs = std::filesystem;

// A path in the temporary directory, unique to this process.
inline fs::path TempPath(const std::string& name) {
  return fs::temp_directory_path() / ("vmocap_bvh_test_" + std::to_string(::getpid()) + "_" + name);
}

// Writes `text` to a temporary file, imports it and removes the file.
inline MotionClip ImportText(const std::string& text,
                             const std::string& name,
                             BvhImportInfo* info = nullptr) {
  const fs::path path = TempPath(name);
  WriteFileAtomically(path, text);
  try {
    MotionClip clip = ImportBvh(path, info);
    fs::remove(path);
    return clip;
  } catch (...) {
    fs::remove(path);
    throw;
  }
}

// The landmarks of each of `poses` (camera or scene frame, as the poses are).
inline std::vector<Landmarks3d> ClipLandmarks(const BodyModel& model,
                                              const std::vector<BodyPose>& poses) {
  std::vector<Landmarks3d> out;
  BodyKinematics kinematics;
  for (const BodyPose& pose : poses) {
    ForwardKinematics(model, pose, &kinematics);
    out.push_back(LandmarkPositions(model, kinematics));
  }
  return out;
}

// ../shared/data/bvh (VMOCAP_SHARED_DIR is the test targets' compile definition).
inline fs::path SharedBvhDir() { return fs::path(VMOCAP_SHARED_DIR) / "data" / "bvh"; }

// The .bvh files there, sorted; none when the folder is absent.
inline std::vector<fs::path> SharedBvhFiles() {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(SharedBvhDir(), ec)) return files;
  for (const auto& entry : fs::directory_iterator(SharedBvhDir())) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace vmocap::testing
