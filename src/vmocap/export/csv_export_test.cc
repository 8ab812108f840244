// MotionToCsv: the header, one row per frame and landmark, empty cells for absent fields.
#include "vmocap/export/csv_export.h"

#include <gtest/gtest.h>

#include <sstream>

namespace vmocap {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

MotionFile TwoFrames() {
  MotionFile m;
  m.fps = 12;
  for (int f = 4; f < 6; ++f) {
    MotionFrame frame;
    frame.frame = f;
    Landmarks3d cam, world;
    for (int l = 0; l < kNumLandmarks; ++l) {
      frame.joints[l] = Eigen::Vector2d(100 + l, 200.25);
      cam[l] = Eigen::Vector3d(0.5, -0.25, 3);
      world[l] = Eigen::Vector3d(0.125, 1, 0.0625 * l);
    }
    frame.joints3d = cam;
    if (f == 4) frame.joints3d_world = world;
    std::array<bool, kNumLandmarks> visible;
    visible.fill(true);
    visible[Index(Landmark::kRWrist)] = false;
    frame.visible = visible;
    if (f == 4) {
      std::array<double, kNumLandmarks> sure;
      sure.fill(0.875);
      sure[Index(Landmark::kRWrist)] = 0.0625;
      frame.landmark_confidence = sure;
    }
    m.frames.push_back(frame);
  }
  return m;
}

TEST(CsvExportTest, OneRowPerFrameAndLandmark) {
  const std::vector<std::string> lines = Lines(MotionToCsv(TwoFrames()));
  ASSERT_EQ(lines.size(), 1u + 2 * kNumLandmarks);
  EXPECT_EQ(lines[0], kCsvHeader);
  EXPECT_EQ(lines[1],
            "4,0.333333,head_top,100.000,200.250,0.500000,-0.250000,3.000000,0.125000,1.000000,"
            "0.000000,1,0.875");
  EXPECT_EQ(lines[1 + Index(Landmark::kRWrist)].substr(0, 13), "4,0.333333,r_");
  const std::string wrist = lines[1 + Index(Landmark::kRWrist)];
  EXPECT_EQ(wrist.substr(wrist.size() - 8), ",0,0.062");  // hidden, unsure
  // The second frame has no world positions and no landmark confidence: empty cells.
  EXPECT_EQ(lines[1 + kNumLandmarks],
            "5,0.416667,head_top,100.000,200.250,0.500000,-0.250000,3.000000,,,,1,");
}

TEST(CsvExportTest, AbsentFieldsAreEmpty) {
  MotionFile m = TwoFrames();
  m.frames.resize(1);
  m.frames[0].joints3d.reset();
  m.frames[0].joints3d_world.reset();
  m.frames[0].visible.reset();
  m.frames[0].landmark_confidence.reset();
  const std::vector<std::string> lines = Lines(MotionToCsv(m));
  EXPECT_EQ(lines[1], "4,0.333333,head_top,100.000,200.250,,,,,,,,");
}

}  // namespace
}  // namespace vmocap
