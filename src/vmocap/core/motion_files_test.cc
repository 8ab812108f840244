#include "vmocap/core/motion_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

class MotionFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vmocap_core_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  // Returns the InputError message of reading `text` as keys.json ("" when it parses).
  std::string KeysError(const std::string& text) {
    try {
      ReadKeysFile(Write("keys.json", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(MotionFilesTest, KeysRoundTrip) {
  KeysFile keys;
  keys.video = "clip.mp4";
  keys.camera = CameraIntrinsics{554.3, 554.3, 319.5, 239.5};
  Keyframe a, b;
  a.frame = 0;
  a.joints[Index(Landmark::kHeadTop)] = Eigen::Vector2d(312.0, 81.5);
  b.frame = 152;
  b.joints[Index(Landmark::kLWrist)] = Eigen::Vector2d(280.1, 240.9);
  keys.keyframes = {b, a};
  keys.exclude = {Part::kRUpperArm};
  const KeysFile back = ReadKeysFile(Write("k.json", KeysToJson(keys)));
  ASSERT_EQ(back.keyframes.size(), 2u);
  EXPECT_EQ(back.keyframes[0].frame, 0);  // sorted
  EXPECT_EQ(*back.keyframes[0].joints[Index(Landmark::kHeadTop)], Eigen::Vector2d(312.0, 81.5));
  EXPECT_FALSE(back.keyframes[0].joints[Index(Landmark::kNeck)].has_value());
  EXPECT_EQ(*back.keyframes[1].joints[Index(Landmark::kLWrist)], Eigen::Vector2d(280.1, 240.9));
  EXPECT_EQ(back.exclude, std::vector<Part>{Part::kRUpperArm});
  ASSERT_TRUE(back.camera.has_value());
  EXPECT_DOUBLE_EQ(back.camera->fx, 554.3);
}

TEST_F(MotionFilesTest, ContractExampleParses) {
  const std::string text = R"({
    "version": 1, "video": "clip.mp4",
    "camera": {"fx": 554.3, "fy": 554.3, "cx": 319.5, "cy": 239.5},
    "keyframes": [
      {"frame": 0,   "joints": {"head_top": [312.0, 81.5], "neck": [310.2, 130.0], "l_wrist": [280.1, 240.9]}},
      {"frame": 152, "joints": {"head_top": [102.4, 83.0], "neck": [101.0, 131.7]}}],
    "exclude": ["r_upper_arm", "r_forearm", "r_hand"]})";
  EXPECT_EQ(KeysError(text), "");
}

TEST_F(MotionFilesTest, BadKeysNameFileFieldAndExpectation) {
  EXPECT_NE(KeysError("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(KeysError(R"({"keyframes": []})").find("keyframes: expected a non-empty array"),
            std::string::npos);
  EXPECT_NE(KeysError(R"({"keyframes": [{"frame": 0, "joints": {"l_hand": [1, 2]}}]})")
                .find("keyframes[0].joints.l_hand: unknown landmark"),
            std::string::npos);
  EXPECT_NE(KeysError(R"({"keyframes": [{"frame": 0, "joints": {"neck": ["a", 2]}}]})")
                .find("keyframes[0].joints.neck[0]: expected a number"),
            std::string::npos);
  EXPECT_NE(KeysError(R"({"keyframes": [{"frame": 0, "joints": {"neck": [null, 2]}}]})")
                .find("expected a number"),
            std::string::npos);
  EXPECT_NE(KeysError(R"({"keyframes": [{"frame": -3, "joints": {}}]})").find("keyframes[0].frame"),
            std::string::npos);
  EXPECT_NE(KeysError(R"({"keyframes": [{"frame": 1, "joints": {}}, {"frame": 1, "joints": {}}]})")
                .find("keyed twice"),
            std::string::npos);
  EXPECT_NE(KeysError(R"({"keyframes": [{"frame": 1, "joints": {}}], "exclude": ["tail"]})")
                .find("exclude[0]: unknown part"),
            std::string::npos);
  EXPECT_NE(KeysError("{}").find("keys.json: keyframes: missing"), std::string::npos);
}

TEST_F(MotionFilesTest, DepthHintsRoundTripAndBadOnesNameTheField) {
  KeysFile keys;
  Keyframe a;
  a.joints[Index(Landmark::kNeck)] = Eigen::Vector2d(1, 2);
  a.depth[Index(Part::kLForearm)] = DepthHint::kToward;
  a.depth[Index(Part::kWaist)] = DepthHint::kAway;
  keys.keyframes = {a};
  const std::string text = KeysToJson(keys);
  EXPECT_NE(text.find(R"("l_forearm": "toward")"), std::string::npos) << text;
  EXPECT_NE(text.find(R"("waist": "away")"), std::string::npos) << text;
  const KeysFile back = ReadKeysFile(Write("k.json", text));
  EXPECT_EQ(back.keyframes[0].depth, a.depth);
  // A keyframe without hints writes none.
  keys.keyframes[0].depth = {};
  EXPECT_EQ(KeysToJson(keys).find("depth"), std::string::npos);

  const std::string k = R"({"keyframes": [{"frame": 3, "joints": {}, "depth": )";
  EXPECT_NE(
      KeysError(k + R"({"l_elbow": "toward"}}]})").find("keyframes[0].depth.l_elbow: unknown part"),
      std::string::npos);
  EXPECT_NE(KeysError(k + R"({"l_forearm": "up"}}]})")
                .find(R"(keyframes[0].depth.l_forearm: expected "toward" or "away", got "up")"),
            std::string::npos);
  EXPECT_NE(KeysError(k + R"({"l_forearm": 1}}]})").find("keyframes[0].depth.l_forearm: expected"),
            std::string::npos);
  EXPECT_NE(KeysError(k + R"(["l_forearm"]}]})").find("keyframes[0].depth: expected an object"),
            std::string::npos);
}

TEST_F(MotionFilesTest, KeyframeBeyondVideoIsRejected) {
  const fs::path p = Write(
      "k.json", R"({"keyframes": [{"frame": 0, "joints": {}}, {"frame": 40, "joints": {}}]})");
  const KeysFile keys = ReadKeysFile(p);
  EXPECT_NO_THROW(CheckKeyframesInVideo(keys, 41, p));
  try {
    CheckKeyframesInVideo(keys, 40, p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("keyframes[1].frame: frame 40 is beyond the video (40 frames"),
        std::string::npos);
  }
}

// Issue #23: 64-bit frame numbers and versions are refused, never cut to 32 bits; absurd camera
// values are refused against the video before any work.
TEST_F(MotionFilesTest, FramesAndVersionAreNeverCut) {
  for (const char* frame : {"4294967316", "2147483648", "18446744073709551616"}) {
    EXPECT_NE(
        KeysError(std::string(R"({"keyframes": [{"frame": )") + frame + R"(, "joints": {}}]})")
            .find("keyframes[0].frame: expected an integer in 0..2147483647"),
        std::string::npos)
        << frame;
    const std::string result =
        std::string(R"({"frames": [{"frame": )") + frame + R"(, "joints": {}}]})";
    try {
      ReadMotionFile(Write("r.json", result));
      ADD_FAILURE() << frame << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("frames[0].frame: expected an integer in 0..2147483647"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_NE(KeysError(R"({"version": 4294967297, "keyframes": [{"frame": 0, "joints": {}}]})")
                .find("version: expected 1, got 4294967297"),
            std::string::npos);
}

TEST_F(MotionFilesTest, AbsurdCameraValuesAreRefused) {
  auto camera_error = [&](const std::string& camera) {
    try {
      const fs::path p =
          Write("c.json",
                R"({"camera": )" + camera +
                    R"(, "keyframes": [{"frame": 0, "joints": {"neck": [30, 20]}}]})");
      CheckKeysForVideo(ReadKeysFile(p), 10, 64, 48, p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(camera_error(R"({"fx": 55, "fy": 55, "cx": 31.5, "cy": 23.5})"), "");
  EXPECT_NE(camera_error(R"({"fx": 55, "fy": 55, "cx": -1e9, "cy": 23.5})")
                .find("camera.cx: -1e+09 px is beyond the limit of +-1e6 px"),
            std::string::npos);
  EXPECT_NE(camera_error(R"({"fx": 1e-300, "fy": 1e-300, "cx": 31.5, "cy": 23.5})")
                .find("camera.fx: 1e-300 px is outside 6.4..6400 for this 64x48 video"),
            std::string::npos);
  EXPECT_NE(camera_error(R"({"fx": 55, "fy": 55, "cx": -200, "cy": 23.5})")
                .find("camera.cx: -200 px is outside -64..128"),
            std::string::npos);
  const fs::path far =
      Write("far.json", R"({"keyframes": [{"frame": 0, "joints": {"l_wrist": [1e5, 1e5]}}]})");
  EXPECT_THROW(CheckKeysForVideo(ReadKeysFile(far), 10, 64, 48, far), InputError);
}

TEST_F(MotionFilesTest, MotionRoundTripAsTruth) {
  MotionFile m;
  m.video = "video.mp4";
  m.width = 640;
  m.height = 480;
  m.fps = 25;
  m.camera = CameraIntrinsics{500, 500, 319.5, 239.5};
  MotionFrame f;
  f.frame = 3;
  Landmarks3d p3;
  std::array<bool, kNumLandmarks> vis;
  for (int l = 0; l < kNumLandmarks; ++l) {
    f.joints[l] = Eigen::Vector2d(l, 2.5 * l);
    p3[l] = Eigen::Vector3d(0.1 * l, -0.2, 3);
    vis[l] = l % 3 != 0;
  }
  f.joints3d = p3;
  f.visible = vis;
  f.residual = 2.5;
  m.frames = {f};
  const MotionFile back = ReadMotionFile(Write("truth.json", MotionToJson(m, true)));
  ASSERT_EQ(back.frames.size(), 1u);
  EXPECT_EQ(back.frames[0].frame, 3);
  EXPECT_EQ(back.frames[0].joints[7], Eigen::Vector2d(7, 17.5));
  EXPECT_EQ((*back.frames[0].joints3d)[5], Eigen::Vector3d(0.5, -0.2, 3));
  EXPECT_EQ(*back.frames[0].visible, vis);
  EXPECT_DOUBLE_EQ(*back.frames[0].residual, 2.5);
  EXPECT_FALSE(back.frames[0].confidence.has_value());
  EXPECT_EQ(back.width, 640);
}

TEST_F(MotionFilesTest, WorldFieldsRoundTrip) {
  MotionFile m;
  m.fps = 30;
  m.world_up = "z";
  CameraFromWorld pose;
  pose.rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  pose.translation = Eigen::Vector3d(0.1, 1.2, 3.4);
  m.camera_from_world = pose;
  MotionFrame f;
  Landmarks3d p3;
  for (int l = 0; l < kNumLandmarks; ++l) {
    f.joints[l] = Eigen::Vector2d(l, l);
    p3[l] = Eigen::Vector3d(0.1 * l, 0.5, 1.0 - 0.05 * l);
  }
  f.joints3d_world = p3;
  f.contacts = FootContacts{true, false, false, true};
  f.feet_world = {{{0.1, 0.2, 0.0}, {0.1, 0.4, 0.01}, {-0.1, 0.2, 0.12}, {-0.1, 0.4, 0.1}}};
  m.frames = {f};
  const std::string text = MotionToJson(m);
  EXPECT_NE(text.find("\"l_heel\": true"), std::string::npos) << text.substr(0, 400);
  const MotionFile back = ReadMotionFile(Write("result.json", text));
  EXPECT_EQ(back.world_up, "z");
  ASSERT_TRUE(back.camera_from_world.has_value());
  EXPECT_EQ(back.camera_from_world->rotation, pose.rotation);
  EXPECT_EQ(back.camera_from_world->translation, pose.translation);
  EXPECT_EQ((*back.frames[0].joints3d_world)[4], p3[4]);
  EXPECT_EQ(*back.frames[0].contacts, (FootContacts{true, false, false, true}));
  ASSERT_TRUE(back.frames[0].feet_world.has_value());
  EXPECT_EQ((*back.frames[0].feet_world)[2], Eigen::Vector3d(-0.1, 0.2, 0.12));
  // Files without them (the contract's result.json) read as before.
  MotionFile plain;
  plain.frames = {MotionFrame{}};
  const MotionFile plain_back = ReadMotionFile(Write("plain.json", MotionToJson(plain)));
  EXPECT_FALSE(plain_back.world_up || plain_back.camera_from_world ||
               plain_back.frames[0].joints3d_world || plain_back.frames[0].contacts ||
               plain_back.frames[0].feet_world);
}

// MotionToJson writes the frames one at a time into the text; the bytes are those of the whole
// document dumped at once (nlohmann's dump(1), keys sorted), which parsing and dumping reproduces.
TEST_F(MotionFilesTest, FramesWrittenOneByOneGiveTheWholeDocumentsText) {
  MotionFile m;
  m.video = "a \"frames\": [] name.mp4";  // the key's text inside a string must not be matched
  m.fps = 30;
  m.dimensions = {{"hip_width", 0.3}};
  m.keyframe_depth = {{0, {}, {}, {}}};
  for (int i = 0; i < 3; ++i) {
    MotionFrame f;
    f.frame = i;
    for (int l = 0; l < kNumLandmarks; ++l) f.joints[l] = Eigen::Vector2d(l + i, 0.5 * l);
    f.confidence = 0.25 * i;
    f.contacts = FootContacts{i == 0, false, true, false};
    m.frames.push_back(f);
  }
  for (bool as_truth : {false, true}) {
    const std::string text = MotionToJson(m, as_truth);
    EXPECT_EQ(text, nlohmann::json::parse(text).dump(1) + "\n");
    EXPECT_EQ(ReadMotionFile(Write("whole.json", text)).frames.size(), 3u);
  }
  MotionFile empty;
  const std::string text = MotionToJson(empty);
  EXPECT_NE(text.find("\"frames\": []"), std::string::npos) << text;
  EXPECT_EQ(text, nlohmann::json::parse(text).dump(1) + "\n");
}

// keyframe_depth: the sides, the margins of the sides the fit chose (to 0.01 px squared) and the
// parts whose side is a guess.
TEST_F(MotionFilesTest, KeyframeDepthCarriesTheMarginsAndTheGuesses) {
  MotionFile m;
  m.frames = {MotionFrame{}};
  KeyframeDepth k{12, {}, {}, {}};
  k.depth[Index(Part::kRForearm)] = DepthHint::kAway;
  k.depth[Index(Part::kWaist)] = DepthHint::kToward;
  k.depth[Index(Part::kLFoot)] = DepthHint::kToward;  // a hint: no margin
  k.margin[Index(Part::kRForearm)] = 0.1234;
  k.margin[Index(Part::kWaist)] = 250.0;
  k.unsure[Index(Part::kRForearm)] = true;
  m.keyframe_depth = {k};
  const nlohmann::json j = nlohmann::json::parse(MotionToJson(m));
  EXPECT_EQ(j.at("keyframe_depth"), nlohmann::json::parse(R"([{"frame": 12,
              "depth": {"l_foot": "toward", "r_forearm": "away", "waist": "toward"},
              "margin": {"r_forearm": 0.12, "waist": 250.0}, "unsure": ["r_forearm"]}])"));
}

// keyframe_side_doubts: per doubtful limb pair, its frame and the two distances to 0.1 px; left
// out when there is none.
TEST_F(MotionFilesTest, KeyframeSideDoubtsNameTheLimbAndTheDistances) {
  MotionFile m;
  m.frames = {MotionFrame{}};
  EXPECT_FALSE(nlohmann::json::parse(MotionToJson(m)).contains("keyframe_side_doubts"));
  m.keyframe_side_doubts = {{0, true, 98.04, 23.46}, {14, false, 84.0, 20.0}};
  const nlohmann::json j = nlohmann::json::parse(MotionToJson(m));
  EXPECT_EQ(j.at("keyframe_side_doubts"), nlohmann::json::parse(R"([
              {"frame": 0, "limb": "legs", "keyed_px": 98.0, "swapped_px": 23.5},
              {"frame": 14, "limb": "arms", "keyed_px": 84.0, "swapped_px": 20.0}])"));
}

TEST_F(MotionFilesTest, BadWorldFieldsNameTheField) {
  const std::string frame = R"({"frame": 0, "joints": {}})";
  auto error = [&](const std::string& extra_top, const std::string& extra_frame) {
    std::string joints;
    for (int l = 0; l < kNumLandmarks; ++l)
      joints += (l ? "," : "") + std::string("\"") + LandmarkName(LandmarkAt(l)) + "\": [1, 2]";
    const std::string text = "{" + extra_top + R"("frames": [{"frame": 0, "joints": {)" + joints +
                             "}" + extra_frame + "}]}";
    try {
      ReadMotionFile(Write("bad.json", text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("", ""), "");
  EXPECT_NE(error(R"("world_up": "x", )", "").find("world_up"), std::string::npos);
  EXPECT_NE(error("", R"(, "contacts": {"l_knee": true})").find("frames[0].contacts.l_knee"),
            std::string::npos);
  EXPECT_NE(error("", R"(, "contacts": {"l_toe": 1})").find("expected true/false"),
            std::string::npos);
  EXPECT_NE(error("", R"(, "feet_world": {"l_heel": [0, 0, 0]})").find("frames[0].feet_world"),
            std::string::npos);
  EXPECT_NE(error("",
                  R"(, "feet_world": {"l_heel": [0, 0], "l_toe": [0, 0, 0], "r_heel": [0, 0, 0],)"
                  R"( "r_toe": [0, 0, 0]})")
                .find("frames[0].feet_world.l_heel"),
            std::string::npos);
  EXPECT_NE(error(R"("camera_from_world": {"R": [[1, 0], [0, 1]], "t": [0, 0, 0]}, )", "")
                .find("camera_from_world.R"),
            std::string::npos);
}

TEST_F(MotionFilesTest, LandmarkConfidenceRoundTripsAndBadOnesNameTheField) {
  MotionFile m;
  MotionFrame f;
  std::array<double, kNumLandmarks> sure;
  for (int l = 0; l < kNumLandmarks; ++l) {
    f.joints[l] = Eigen::Vector2d(l, l);
    sure[l] = 0.05 * l;
  }
  MotionFrame plain = f;
  f.landmark_confidence = sure;
  m.frames = {f, plain};
  const MotionFile back = ReadMotionFile(Write("sure.json", MotionToJson(m)));
  ASSERT_TRUE(back.frames[0].landmark_confidence.has_value());
  EXPECT_EQ(*back.frames[0].landmark_confidence, sure);
  EXPECT_FALSE(back.frames[1].landmark_confidence.has_value());
  // A value outside 0..1, a landmark left out, an unknown one: the field named.
  auto error = [&](const std::string& value) {
    std::string text = MotionToJson(m);
    const std::string key = "\"l_wrist\": 0.30000000000000004";
    const size_t at = text.find(key);
    if (at == std::string::npos) return std::string("no l_wrist in ") + text.substr(0, 300);
    text.replace(at, key.size(), value);
    try {
      ReadMotionFile(Write("bad_sure.json", text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("\"l_wrist\": 1.5").find("frames[0].landmark_confidence.l_wrist"),
            std::string::npos);
  EXPECT_NE(error("\"l_wrist\": 1.5").find("0..1"), std::string::npos);
  EXPECT_NE(error("\"l_wristx\": 0.3").find("frames[0].landmark_confidence"), std::string::npos);
  EXPECT_NE(error("\"pelvis\": 0").find("landmark l_wrist missing (all 20 expected)"),
            std::string::npos);
}

TEST_F(MotionFilesTest, KeysCameraTiltIsReadCheckedAndWritten) {
  const std::string base = R"({"keyframes": [{"frame": 0, "joints": {}}])";
  const KeysFile keys =
      KeysFromJson(base + R"(, "camera_tilt": {"pitch_deg": 12.5, "roll_deg": -1}})", "k.json");
  ASSERT_TRUE(keys.camera_tilt.has_value());
  EXPECT_EQ(keys.camera_tilt->pitch_deg, 12.5);
  EXPECT_EQ(keys.camera_tilt->roll_deg, -1);
  const KeysFile back = KeysFromJson(KeysToJson(keys), "k.json");
  EXPECT_EQ(back.camera_tilt->pitch_deg, 12.5);
  EXPECT_FALSE(KeysFromJson(base + "}", "k.json").camera_tilt.has_value());
  EXPECT_NE(KeysError(base + R"(, "camera_tilt": {"pitch_deg": 95, "roll_deg": 0}})")
                .find("camera_tilt.pitch_deg"),
            std::string::npos);
  EXPECT_NE(KeysError(base + R"(, "camera_tilt": {"pitch_deg": 5}})").find("roll_deg"),
            std::string::npos);
}

TEST_F(MotionFilesTest, AtomicWriteLeavesNoTemporary) {
  const fs::path p = dir_ / "out.json";
  WriteFileAtomically(p, "hello");
  EXPECT_EQ(ReadTextFile(p), "hello");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  EXPECT_THROW(WriteFileAtomically(dir_ / "no_such_folder" / "x.json", "x"), InputError);
  EXPECT_THROW(CheckNotSameFile(p, p), InputError);
}

}  // namespace
}  // namespace vmocap
