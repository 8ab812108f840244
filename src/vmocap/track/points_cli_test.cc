// `vmocap points` end to end: bad input exits 2 naming the file and the field; good input writes a
// tracks.json that reads back.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "vmocap/core/files.h"
#include "vmocap/export/tracks_file.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

class PointsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vmocap_points_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    cv::Mat texture(120, 160, CV_8UC1);
    cv::randu(texture, 0, 255);
    cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.5);
    VideoWriter writer(dir_ / "clip.mp4", 160, 120, 25);
    for (int f = 0; f < 8; ++f) {
      cv::Mat bgr;
      cv::cvtColor(texture, bgr, cv::COLOR_GRAY2BGR);
      writer.Write(bgr);
    }
    writer.Close();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes keys.json with l_wrist / l_hand_tip at (x, y) and (x, y + 4) in frames 0 and `last`.
  fs::path Keys(double x, double y, int last) {
    std::ostringstream text;
    text << R"({"version": 1, "video": "clip.mp4", "keyframes": [)";
    for (int f : {0, last}) {
      text << (f ? "," : "") << R"({"frame": )" << f << R"(, "joints": {"l_wrist": [)" << x << ", "
           << y << R"(], "l_hand_tip": [)" << x << ", " << y + 4
           << R"(], "head_top": [80, 0], "l_ankle": [80, 119]}})";
    }
    text << "]}";
    const fs::path path = dir_ / "keys.json";
    WriteFileAtomically(path, text.str());
    return path;
  }

  // Runs vmocap points with `arguments` (the template tracker alone unless they say otherwise:
  // these keys hold too little of a body to fit the model); returns the exit code and fills `err`
  // with stderr.
  int Run(const std::string& arguments,
          std::string* err,
          const std::string& tracker = "appearance") {
    const fs::path err_path = dir_ / "stderr.txt";
    const std::string command = std::string(VMOCAP_BINARY) + " points " +
                                (dir_ / "clip.mp4").string() + " --out " +
                                (dir_ / "tracks.json").string() + " --tracker " + tracker + " " +
                                arguments + " 2> " + err_path.string();
    const int status = std::system(command.c_str());
    *err = ReadTextFile(err_path);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  fs::path dir_;
};

TEST_F(PointsCli, WritesTracksThatReadBack) {
  std::string err;
  ASSERT_EQ(Run("--keys " + Keys(60, 50, 7).string() + " --points l_hand", &err), 0) << err;
  const TracksFile file = ReadTracksFile(dir_ / "tracks.json");
  EXPECT_EQ(file.width, 160);
  ASSERT_EQ(file.tracks.tracks.size(), 1u);
  EXPECT_EQ(file.tracks.num_frames(), 8);
  EXPECT_EQ(file.tracks.tracks[0].state[3], TrackState::kTracked);
  EXPECT_LT((file.tracks.tracks[0].position[3] - Eigen::Vector2d(60, 52)).norm(), 0.5);
}

TEST_F(PointsCli, KeysWithoutThePointsLandmarksExitTwo) {
  std::string err;
  const fs::path keys = Keys(60, 50, 7);
  EXPECT_EQ(Run("--keys " + keys.string() + " --points l_hand,r_foot", &err), 2);
  EXPECT_NE(err.find(keys.string()), std::string::npos) << err;
  EXPECT_NE(err.find("keyframes[*].joints"), std::string::npos) << err;
  EXPECT_NE(err.find("r_ankle"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "tracks.json"));
}

TEST_F(PointsCli, TemplateOutsideTheImageExitsTwo) {
  std::string err;
  EXPECT_EQ(Run("--keys " + Keys(163, 50, 7).string() + " --points l_hand", &err), 2);
  EXPECT_NE(err.find("keyframes[0].joints.l_wrist"), std::string::npos) << err;
  EXPECT_NE(err.find("outside the 160x120 image"), std::string::npos) << err;
}

TEST_F(PointsCli, KeyframeBeyondTheVideoExitsTwo) {
  std::string err;
  EXPECT_EQ(Run("--keys " + Keys(60, 50, 8).string() + " --points l_hand", &err), 2);
  EXPECT_NE(err.find("keyframes[1].frame"), std::string::npos) << err;
  EXPECT_NE(err.find("8 frames"), std::string::npos) << err;
}

TEST_F(PointsCli, UnknownPointNameExitsTwo) {
  std::string err;
  EXPECT_EQ(Run("--keys " + Keys(60, 50, 7).string() + " --points l_hand,nose", &err), 2);
  EXPECT_NE(err.find("--points"), std::string::npos) << err;
  EXPECT_NE(err.find("nose"), std::string::npos) << err;
}

TEST_F(PointsCli, ModelTrackerWithKeysTooThinForTheBodyExitsTwo) {
  std::string err;
  // Four landmarks, one on the trunk: the body model cannot be fitted to guide the tracker.
  EXPECT_EQ(Run("--keys " + Keys(60, 50, 7).string() + " --points l_hand", &err, "model"), 2);
  EXPECT_NE(err.find("keys.json"), std::string::npos) << err;
  EXPECT_NE(err.find("keyframes[0]"), std::string::npos) << err;
  EXPECT_NE(err.find("too few landmarks"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "tracks.json"));
  EXPECT_EQ(Run("--keys " + Keys(60, 50, 7).string() + " --tracker nonsense", &err, "model"), 2);
}

TEST_F(PointsCli, BadModeExitsTwoNamingTheOption) {
  std::string err;
  EXPECT_EQ(Run("--keys " + Keys(60, 50, 7).string() + " --mode sideways", &err, "model"), 2);
  EXPECT_NE(err.find("--mode"), std::string::npos) << err;
  EXPECT_NE(err.find("expected planar or 3d"), std::string::npos) << err;
  // The appearance tracker has no model whose motion --mode could choose.
  EXPECT_EQ(Run("--keys " + Keys(60, 50, 7).string() + " --mode 3d", &err), 2);
  EXPECT_NE(err.find("--tracker model"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "tracks.json"));
}

TEST_F(PointsCli, AskingForAnExcludedPointExitsTwoNamingExclude) {
  std::string text = ReadTextFile(Keys(60, 50, 7));
  text.insert(text.rfind('}'), R"(, "exclude": ["l_hand"])");
  const fs::path keys = dir_ / "keys_excluded.json";
  WriteFileAtomically(keys, text);
  std::string err;
  EXPECT_EQ(Run("--keys " + keys.string() + " --points l_hand", &err), 2);
  EXPECT_NE(err.find("exclude"), std::string::npos) << err;
  EXPECT_NE(err.find("l_hand"), std::string::npos) << err;
}

}  // namespace
}  // namespace vmocap
