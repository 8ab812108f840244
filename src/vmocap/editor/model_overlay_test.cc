// The editor's model overlay: skeleton lines, outlines and the default pose.
#include "vmocap/editor/model_overlay.h"

#include <gtest/gtest.h>

#include <set>

namespace vmocap::editor {
namespace {

const BodyModel& Model() {
  static const BodyModel model(BodyDimensions::ForHeight(1.7));
  return model;
}

TEST(ModelOverlay, SkeletonJoinsEachLandmarkToItsAnatomicalNeighbour) {
  const std::vector<SkeletonEdge> edges = SkeletonEdges(Model());
  ASSERT_EQ(edges.size(), 19u);
  std::set<std::pair<Landmark, Landmark>> got;
  std::set<Landmark> children;
  for (const SkeletonEdge& e : edges) {
    got.insert({e.from, e.to});
    children.insert(e.to);
  }
  EXPECT_EQ(children.size(), 19u);  // every landmark but the pelvis hangs from exactly one line
  EXPECT_EQ(children.count(Landmark::kPelvis), 0u);
  for (const auto& expected : std::vector<std::pair<Landmark, Landmark>>{
           {Landmark::kPelvis, Landmark::kChest},
           {Landmark::kChest, Landmark::kNeck},
           {Landmark::kNeck, Landmark::kHeadTop},
           {Landmark::kNeck, Landmark::kLShoulder},
           {Landmark::kNeck, Landmark::kRShoulder},
           {Landmark::kLShoulder, Landmark::kLElbow},
           {Landmark::kLElbow, Landmark::kLWrist},
           {Landmark::kLWrist, Landmark::kLHandTip},
           {Landmark::kPelvis, Landmark::kLHip},
           {Landmark::kPelvis, Landmark::kRHip},
           {Landmark::kRHip, Landmark::kRKnee},
           {Landmark::kRKnee, Landmark::kRAnkle},
           {Landmark::kRAnkle, Landmark::kRToe},
       }) {
    EXPECT_EQ(got.count(expected), 1u)
        << LandmarkName(expected.first) << " -> " << LandmarkName(expected.second);
  }
}

TEST(ModelOverlay, OutlinesCoverEveryPartAndSplitTheNeckToCrownLine) {
  const std::vector<PartOutline> outlines = PartOutlines(Model());
  ASSERT_EQ(outlines.size(), 16u);
  const PartOutline& neck = outlines[Index(Part::kNeck)];
  const PartOutline& head = outlines[Index(Part::kHead)];
  EXPECT_EQ(neck.a, Landmark::kNeck);
  EXPECT_EQ(neck.b, Landmark::kHeadTop);
  EXPECT_EQ(head.a, Landmark::kNeck);
  EXPECT_DOUBLE_EQ(neck.t_start, 0);
  EXPECT_DOUBLE_EQ(neck.t_end, head.t_start);
  EXPECT_DOUBLE_EQ(head.t_end, 1);
  const BodyDimensions& d = Model().dimensions();
  EXPECT_NEAR(neck.t_end, d.neck / (d.neck + d.head), 1e-12);
  const PartOutline& shin = outlines[Index(Part::kLShin)];
  EXPECT_EQ(shin.a, Landmark::kLKnee);
  EXPECT_EQ(shin.b, Landmark::kLAnkle);
  for (const PartOutline& o : outlines) {
    EXPECT_GT(o.radius_start_m, 0) << PartName(o.part);
    EXPECT_GT(o.radius_end_m, 0) << PartName(o.part);
  }
}

TEST(ModelOverlay, DefaultPoseStandsInTheMiddleThreeQuartersHigh) {
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  const auto p = DefaultLandmarks(Model(), camera);
  double top = 1e9, bottom = -1e9, left = 1e9, right = -1e9;
  for (const auto& q : p) {
    top = std::min(top, q.y());
    bottom = std::max(bottom, q.y());
    left = std::min(left, q.x());
    right = std::max(right, q.x());
  }
  EXPECT_NEAR((top + bottom) / 2, 119.5, 1e-9);
  EXPECT_NEAR((left + right) / 2, 159.5, 1e-9);
  // Crown to toe is the model's height at the pelvis depth: about 3/4 of the image (feet are
  // nearer).
  EXPECT_NEAR(bottom - top, 0.75 * 240, 0.08 * 240);
  // The subject faces the camera: their left is the image's right; the hands hang clear of the
  // hips.
  EXPECT_GT(p[Index(Landmark::kLShoulder)].x(), p[Index(Landmark::kRShoulder)].x());
  EXPECT_GT(p[Index(Landmark::kLWrist)].x(), p[Index(Landmark::kLHip)].x() + 10);
  EXPECT_LT(p[Index(Landmark::kRWrist)].x(), p[Index(Landmark::kRHip)].x() - 10);
  EXPECT_LT(p[Index(Landmark::kHeadTop)].y(), p[Index(Landmark::kNeck)].y());
  EXPECT_NEAR(TorsoLengthM(Model()),
              (p[Index(Landmark::kNeck)] - p[Index(Landmark::kPelvis)]).norm() /
                  (camera.fy / (camera.fy * 1.7 / (0.75 * 240))),
              1e-6);
}

}  // namespace
}  // namespace vmocap::editor
