// MotionToCsv: result.json's frames flattened to one CSV row per frame and landmark.
#include "vmocap/export/csv_export.h"

#include <cmath>
#include <cstdio>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {

void AppendPoint(const std::optional<Landmarks3d>& points, int landmark, std::string* out) {
  char cell[96];
  if (points) {
    const Eigen::Vector3d& p = (*points)[landmark];
    std::snprintf(cell, sizeof cell, ",%.6f,%.6f,%.6f", p.x(), p.y(), p.z());
  } else {
    std::snprintf(cell, sizeof cell, ",,,");
  }
  *out += cell;
}

}  // namespace

std::string MotionToCsv(const MotionFile& motion) {
  VMOCAP_CHECK(std::isfinite(motion.fps) && motion.fps > 0) << "fps " << motion.fps;
  std::string out = std::string(kCsvHeader) + "\n";
  char cell[128];
  for (const MotionFrame& frame : motion.frames) {
    for (int l = 0; l < kNumLandmarks; ++l) {
      std::snprintf(cell,
                    sizeof cell,
                    "%d,%.6f,%s,%.3f,%.3f",
                    frame.frame,
                    frame.frame / motion.fps,
                    LandmarkName(LandmarkAt(l)).c_str(),
                    frame.joints[l].x(),
                    frame.joints[l].y());
      out += cell;
      AppendPoint(frame.joints3d, l, &out);
      AppendPoint(frame.joints3d_world, l, &out);
      out += frame.visible ? ((*frame.visible)[l] ? ",1" : ",0") : ",";
      if (frame.landmark_confidence) {
        std::snprintf(cell, sizeof cell, ",%.3f\n", (*frame.landmark_confidence)[l]);
        out += cell;
      } else {
        out += ",\n";
      }
    }
  }
  return out;
}

void WriteCsvFile(const std::filesystem::path& path, const MotionFile& motion) {
  WriteFileAtomically(path, MotionToCsv(motion));
}

}  // namespace vmocap
