// Internals shared by the readers and writers of keys.json (keys_file.cc) and result.json /
// truth.json (motion_files.cc): each throws InputError naming the file, the field and what was
// expected (json_fields.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"

namespace vmocap::file_fields {

// A number for messages: "1e-300", "-1e+09", "640".
std::string Shown(double value);
// A video frame index (a 32-bit int: larger values are refused, never cut).
int FrameIndex(const nlohmann::json& value,
               const std::filesystem::path& path,
               const std::string& where);
// [x, y] pixels, [x, y, z] metres: finite numbers.
Eigen::Vector2d Point2(const nlohmann::json& value,
                       const std::filesystem::path& path,
                       const std::string& where);
Eigen::Vector3d Point3(const nlohmann::json& value,
                       const std::filesystem::path& path,
                       const std::string& where);
// The landmark `name` names (the contract's 20).
Landmark LandmarkKey(const std::string& name,
                     const std::filesystem::path& path,
                     const std::string& where);
// A "camera" object {fx, fy, cx, cy} (pixels), and its JSON.
CameraIntrinsics ReadIntrinsics(const nlohmann::json& j, const std::filesystem::path& path);
nlohmann::json IntrinsicsToJson(const CameraIntrinsics& c);
// {part: "toward" | "away"} of the parts `depth` gives, as keys.json's hints and result.json's
// keyframe_depth write them.
nlohmann::json DepthToJson(const std::array<std::optional<DepthHint>, kNumParts>& depth);

}  // namespace vmocap::file_fields
