// CSV export of result.json's motion for spreadsheets and scripts: one row per frame and landmark.
#pragma once

#include <filesystem>
#include <string>

#include "vmocap/core/motion_files.h"

namespace vmocap {

// The header row MotionToCsv writes.
inline constexpr const char* kCsvHeader =
    "frame,time_s,landmark,x_px,y_px,x_cam_m,y_cam_m,z_cam_m,x_world_m,y_world_m,z_world_m,visible,"
    "landmark_confidence";

// Returns CSV text of `motion` (VMOCAP_CHECK: fps > 0): kCsvHeader, then for each frame in order
// and each of the 20 landmarks in the contract's order one row: the video frame, its time (frame /
// fps, seconds, 6 decimals), the landmark's name, its pixel position (3 decimals), its camera-frame
// and world-frame positions (metres, 6 decimals; empty where the frame has no joints3d /
// joints3d_world), 1/0 for visible (empty without a visibility map) and the landmark's confidence
// (0..1, 3 decimals; empty without landmark_confidence). Lines end in "\n"; no field needs quoting.
std::string MotionToCsv(const MotionFile& motion);

// Writes MotionToCsv(motion) to `path` atomically (core/files.h).
void WriteCsvFile(const std::filesystem::path& path, const MotionFile& motion);

}  // namespace vmocap
