// tracks.json: TracksToJson and ReadTracksFile round-trip every field and reject a bad one by name.
#include "vmocap/export/tracks_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

TEST(TracksFile, RoundTripsAndRejectsBadFields) {
  const fs::path dir =
      fs::temp_directory_path() / ("vmocap_tracks_file_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  TracksFile file;
  file.video = "clip.mp4";
  file.width = 320;
  file.height = 240;
  file.fps = 25;
  file.tracks.first_frame = 3;
  file.tracks.last_frame = 5;
  PointTrack track;
  track.point = TrackedPoint::kRFoot;
  track.template_size = 24;
  track.position = {{1.5, 2.25}, {3, 4}, {5.125, 6}};
  track.angle_rad = {0.5, -1.25, 3.0};
  track.confidence = {1, 0.5, 0};
  track.state = {TrackState::kKeyframe, TrackState::kTracked, TrackState::kLost};
  file.tracks.tracks.push_back(track);
  const std::string text = TracksToJson(file);
  WriteFileAtomically(dir / "tracks.json", text);
  const TracksFile back = ReadTracksFile(dir / "tracks.json");
  EXPECT_EQ(TracksToJson(back), text);
  ASSERT_EQ(back.tracks.tracks.size(), 1u);
  EXPECT_EQ(back.tracks.tracks[0].position[2], Eigen::Vector2d(5.125, 6));
  EXPECT_EQ(back.tracks.tracks[0].state[2], TrackState::kLost);
  EXPECT_EQ(back.tracks.tracks[0].angle_rad[1], -1.25);

  std::string bad = text;
  bad.replace(bad.find("\"lost\""), 6, "\"gone\"");
  WriteFileAtomically(dir / "bad.json", bad);
  try {
    ReadTracksFile(dir / "bad.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frames[2].points.r_foot.state"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vmocap
