// The body model's skeleton, outlines and default pose for the editor's page (model_overlay.h).
#include "vmocap/editor/model_overlay.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>

#include "vmocap/core/error.h"

namespace vmocap::editor {

namespace {

// Returns the landmarks at rest (identity rotations), camera frame.
Landmarks3d RestLandmarks(const BodyModel& model) {
  BodyKinematics kinematics;
  ForwardKinematics(model, BodyPose(), &kinematics);
  return LandmarkPositions(model, kinematics);
}

}  // namespace

std::vector<SkeletonEdge> SkeletonEdges(const BodyModel& model) {
  const Landmarks3d rest = RestLandmarks(model);
  std::vector<SkeletonEdge> edges;
  for (int l = 0; l < kNumLandmarks; ++l) {
    const Landmark landmark = LandmarkAt(l);
    const LandmarkAnchor& anchor = model.anchor(landmark);
    // A landmark at its part's joint hangs from the parent part; a tip hangs from its own part.
    // Join it to the nearer of that part's own landmarks (its joint and its end: a shoulder joins
    // the neck rather than the mid-spine), going up the tree when the part has neither (the head's
    // joint is unmarked).
    std::optional<Part> part = anchor.point_in_part.isZero() ? ParentOf(anchor.part) : anchor.part;
    std::optional<Landmark> best;
    for (; part && !best; part = ParentOf(*part)) {
      double best_distance = std::numeric_limits<double>::infinity();
      for (const std::optional<Landmark> candidate :
           {LandmarkAtPartJoint(*part), LandmarkAtPartEnd(*part)}) {
        if (!candidate || *candidate == landmark) continue;
        const double distance = (rest[Index(*candidate)] - rest[l]).norm();
        if (distance < best_distance) {
          best_distance = distance;
          best = candidate;
        }
      }
    }
    if (best) edges.push_back({*best, landmark});  // none for the pelvis: the root
  }
  return edges;
}

std::vector<PartOutline> PartOutlines(const BodyModel& model) {
  const BodyDimensions& d = model.dimensions();
  std::vector<PartOutline> outlines;
  for (int i = 0; i < kNumParts; ++i) {
    const Part part = PartAt(i);
    PartOutline outline;
    outline.part = part;
    outline.radius_start_m = d.radius_start[i].x();
    outline.radius_end_m = d.radius_end[i].x();
    const std::optional<Landmark> joint = LandmarkAtPartJoint(part);
    const std::optional<Landmark> end = LandmarkAtPartEnd(part);
    if (joint && end) {
      outline.a = *joint;
      outline.b = *end;
    } else {
      // The neck (no end landmark) and the head (no joint landmark) share the neck-to-crown line.
      const double neck = model.end_in_part(Part::kNeck).norm();
      const double head = model.end_in_part(Part::kHead).norm();
      outline.a = *LandmarkAtPartJoint(Part::kNeck);
      outline.b = *LandmarkAtPartEnd(Part::kHead);
      const double split = neck / (neck + head);
      outline.t_start = joint ? 0 : split;
      outline.t_end = joint ? split : 1;
    }
    outlines.push_back(outline);
  }
  return outlines;
}

double TorsoLengthM(const BodyModel& model) {
  const Landmarks3d rest = RestLandmarks(model);
  return (rest[Index(Landmark::kNeck)] - rest[Index(Landmark::kPelvis)]).norm();
}

std::array<Eigen::Vector2d, kNumLandmarks> DefaultLandmarks(const BodyModel& model,
                                                            const PinholeCamera& camera) {
  // Arms 20 degrees and legs 4 degrees away from the body (about the optical axis), so no two
  // handles start on top of each other. The subject faces the camera: their left (+x) is the
  // image's right.
  constexpr double kArm = 20 * std::numbers::pi / 180, kLeg = 4 * std::numbers::pi / 180;
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  BodyPose pose;
  pose.rotation[Index(Part::kLUpperArm)] = Eigen::AngleAxisd(-kArm, axis);
  pose.rotation[Index(Part::kRUpperArm)] = Eigen::AngleAxisd(kArm, axis);
  pose.rotation[Index(Part::kLThigh)] = Eigen::AngleAxisd(-kLeg, axis);
  pose.rotation[Index(Part::kRThigh)] = Eigen::AngleAxisd(kLeg, axis);
  pose.root_position = Eigen::Vector3d(0, 0, camera.fy * model.height() / (0.75 * camera.height));
  BodyKinematics kinematics;
  ForwardKinematics(model, pose, &kinematics);
  const Landmarks3d points = LandmarkPositions(model, kinematics);
  std::array<Eigen::Vector2d, kNumLandmarks> pixels;
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d high = -low;
  for (int l = 0; l < kNumLandmarks; ++l) {
    pixels[l] = camera.Project(points[l]);
    low = low.cwiseMin(pixels[l]);
    high = high.cwiseMax(pixels[l]);
  }
  const Eigen::Vector2d centre((camera.width - 1) / 2.0, (camera.height - 1) / 2.0);
  const Eigen::Vector2d shift = centre - (low + high) / 2;
  for (auto& p : pixels) p += shift;
  return pixels;
}

}  // namespace vmocap::editor
