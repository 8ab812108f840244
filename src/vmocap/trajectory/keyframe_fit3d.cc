// The 3D keyframe fit in named steps: depths from foreshortening, fit together, choose depth sides,
// fit together again, scale.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/core/parallel.h"
#include "vmocap/trajectory/joint_limits_internal.h"
#include "vmocap/trajectory/keyframe_fit3d_internal.h"
#include "vmocap/trajectory/limb_symmetry.h"

namespace vmocap::keyframe_internal {
namespace {

// A segment foreshortened by less than this angle (radians) keeps its image-plane start and is not
// tried on its other depth side: the two sides are then the same pose.
constexpr double kMinDepthRad = 0.15;
// Continuity of the depth choice with the neighbouring keyframes: pixels of residual per radian a
// part turns between them, at neighbours kContinuityFrames apart (halved there, less beyond).
constexpr double kContinuityPxPerRad = 1.0;
constexpr double kContinuityFrames = 30.0;
// A depth side is changed only where it lowers the cost by more than this (pixels squared), in at
// most kMaxRounds rounds of trials.
constexpr double kMinGain = 1e-3;
constexpr int kMaxRounds = 4;
// Iterations of each trial solve of a depth side (a cap below max_iterations): the sides are told
// apart well before convergence, and the joint fit after the choice converges the winner.
constexpr int kTrialIterations = 30;  // docs/experiments/keyframes.md#K11
// The spread of a keyed landmark (pixels) and of the model's fit to a length seen (a fraction):
// what a seen length is known to (SeenLengthsOf).
constexpr double kClickPx = 1.0;
constexpr double kMismatch = 0.01;

bool Excluded(const std::vector<Part>& exclude, Part part) {
  return std::find(exclude.begin(), exclude.end(), part) != exclude.end();
}

// One keyframe and what it needs, for the steps below.
struct KeyframeInput {
  const Keyframe* keyframe;
  const Measured* measured;
};

// The cost (half the sum of squared residuals) of one keyframe's problem at `state`, after solving
// its pose with the shape held (`solve`), or as it is.
double KeyframeCost(double height_m,
                    const PinholeCamera& camera,
                    const KeyframeInput& in,
                    const std::vector<Part>& exclude,
                    Shape shape,
                    KeyframeState* state,
                    int max_iterations) {
  ceres::Problem problem;
  AddKeyframe3d(
      &problem, height_m, &camera, *in.keyframe, *in.measured, exclude, shape.data(), state);
  problem.SetParameterBlockConstant(shape.data());
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(max_iterations), &problem, &summary);
  return summary.final_cost;
}

// The parts of a limb (upper part first) and the depth sides tried for it.
constexpr Part kLimbs[] = {Part::kLUpperArm, Part::kRUpperArm, Part::kLThigh, Part::kRThigh};

// Step 1: each part of `pose` turned out of the image plane by the angle its foreshortening implies
// for `model`'s lengths, in tree order: the trunk's parts by their left-right line (hips,
// shoulders), each limb part by its segment, each about its joint. The side is the keyframe's hint,
// else the one with the lower PoseCost (the fit tries the other side too, step 3).
BodyPose DepthsFromForeshortening(const BodyModel& model,
                                  const PinholeCamera& camera,
                                  const Keyframe& keyframe,
                                  const Measured& measured,
                                  const std::vector<Part>& exclude,
                                  BodyPose pose) {
  const double f = 0.5 * (camera.fx + camera.fy);
  const BodyDimensions& d = model.dimensions();
  struct Turned {
    Part part;
    Landmark from, to;  // keyed ends of the part's line
    double length;      // the line's length in the model
  };
  std::vector<Turned> turned = {
      {Part::kWaist, Landmark::kRHip, Landmark::kLHip, 2 * d.hip_half_width},
      {Part::kChest, Landmark::kRShoulder, Landmark::kLShoulder, 2 * d.shoulder_half_width}};
  for (Part upper : kLimbs) {
    for (int j = 0; j < 3; ++j) {
      const Part part = PartAt(Index(upper) + j);
      turned.push_back({part,
                        *LandmarkAtPartJoint(part),
                        *LandmarkAtPartEnd(part),
                        model.end_in_part(part).norm()});
    }
  }
  for (const Turned& t : turned) {
    if (Excluded(exclude, t.part) || !measured[Index(t.from)] || !measured[Index(t.to)]) continue;
    BodyKinematics k;
    ForwardKinematics(model, pose, &k);
    const Eigen::Matrix3d w = CameraRotations(pose)[Index(t.part)];
    const bool trunk = t.part == Part::kWaist || t.part == Part::kChest;
    const Eigen::Vector3d joint = k.joint_position[Index(t.part)];
    const Eigen::Vector3d d0 =
        trunk
            ? Eigen::Vector3d(w.col(0))
            : Eigen::Vector3d((k.ToCamera(t.part, model.end_in_part(t.part)) - joint).normalized());
    const Eigen::Vector3d ray = joint.normalized();
    // The keyed line's image direction, in the plane square to the line of sight.
    const Eigen::Vector2d image = *keyframe.joints[Index(t.to)] - *keyframe.joints[Index(t.from)];
    const double seen = image.norm() * joint.z() / f;
    Eigen::Vector3d in_plane(image.x(), image.y(), 0);
    in_plane = (in_plane - in_plane.dot(ray) * ray).normalized();
    const double angle = std::acos(std::clamp(seen / t.length, 0.0, 1.0));
    if (!in_plane.allFinite()) continue;
    auto candidate = [&](double sign) {
      const Eigen::Vector3d d1 = std::cos(angle) * in_plane + sign * std::sin(angle) * ray;
      return WithCameraRotation(
          pose, t.part, Eigen::Quaterniond::FromTwoVectors(d0, d1).toRotationMatrix() * w);
    };
    const BodyPose away = candidate(1), toward = candidate(-1);
    if (keyframe.depth[Index(t.part)]) {
      pose = *keyframe.depth[Index(t.part)] == DepthHint::kAway ? away : toward;
    } else {
      pose = PoseCost(model, away) <= PoseCost(model, toward) ? away : toward;
    }
  }
  return pose;
}

// Fits keyframe `i`'s pose alone with the shape held.
void FitPose(double height_m,
             const PinholeCamera& camera,
             const KeysFile& keys,
             const std::vector<Measured>& measured,
             const Shape& shape,
             int i,
             int max_iterations,
             KeyframeState* state) {
  KeyframeCost(height_m,
               camera,
               KeyframeInput{&keys.keyframes[i], &measured[i]},
               keys.exclude,
               shape,
               state,
               max_iterations);
}

// Steps 2 and 4: fits every keyframe and the shape together, the shape held by `belief`.
void FitTogether3d(double height_m,
                   const PinholeCamera& camera,
                   const KeysFile& keys,
                   const std::vector<Measured>& measured,
                   const ShapeBelief& belief,
                   int max_iterations,
                   Shape* shape,
                   std::vector<KeyframeState>* states) {
  ceres::Problem problem;
  for (size_t i = 0; i < states->size(); ++i) {
    AddKeyframe3d(&problem,
                  height_m,
                  &camera,
                  keys.keyframes[i],
                  measured[i],
                  keys.exclude,
                  shape->data(),
                  &(*states)[i]);
  }
  AddShapePrior(&problem, shape->data(), belief, height_m, kShapePriorPxPerSd);
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(max_iterations), &problem, &summary);
}

// The image length of each measured segment of each keyframe, at its depth in `states` (fitted
// with `shape`), for PosteriorBelief: the lengths' evidence. The waist runs from the hips' middle;
// the widths count half.
SeenLengths SeenLengthsOf(double height_m,
                          const PinholeCamera& camera,
                          const KeysFile& keys,
                          const std::vector<Measured>& measured,
                          const Shape& shape,
                          const std::vector<KeyframeState>& states) {
  using L = Landmark;
  struct Seen {
    int parameter;
    L from, to;
    double share;  // of the segment the parameter's length is
  };
  const Seen segments[] = {{kShapeChest, L::kChest, L::kNeck, 1},
                           {kShapeNeckHead, L::kNeck, L::kHeadTop, 1},
                           {kShapeShoulderWidth, L::kLShoulder, L::kRShoulder, 0.5},
                           {kShapeHipWidth, L::kLHip, L::kRHip, 0.5},
                           {kShapeUpperArm, L::kLShoulder, L::kLElbow, 1},
                           {kShapeUpperArm, L::kRShoulder, L::kRElbow, 1},
                           {kShapeForearm, L::kLElbow, L::kLWrist, 1},
                           {kShapeForearm, L::kRElbow, L::kRWrist, 1},
                           {kShapeHand, L::kLWrist, L::kLHandTip, 1},
                           {kShapeHand, L::kRWrist, L::kRHandTip, 1},
                           {kShapeThigh, L::kLHip, L::kLKnee, 1},
                           {kShapeThigh, L::kRHip, L::kRKnee, 1},
                           {kShapeShin, L::kLKnee, L::kLAnkle, 1},
                           {kShapeShin, L::kRKnee, L::kRAnkle, 1},
                           {kShapeFoot, L::kLAnkle, L::kLToe, 1},
                           {kShapeFoot, L::kRAnkle, L::kRToe, 1}};
  const BodyModel model(DimensionsFromShape(shape.data(), height_m));
  const double f = 0.5 * (camera.fx + camera.fy);
  SeenLengths seen;
  for (size_t i = 0; i < states.size(); ++i) {
    const Keyframe& kf = keys.keyframes[i];
    const Measured& m = measured[i];
    const KeyframeState& s = states[i];
    BodyKinematics k;
    ForwardKinematics(
        model, PoseFromParameters(s.root.data(), s.rotation.data(), FacingRotation(s.facing)), &k);
    const Landmarks3d p = LandmarkPositions(model, k);
    auto add =
        [&](int parameter, Eigen::Vector2d a, Eigen::Vector2d b, double depth, double share) {
          const double metres = share * (a - b).norm() * depth / f;
          const double sd =
              std::hypot(share * kClickPx * std::sqrt(2.0) * depth / f, kMismatch * metres);
          seen[parameter].push_back({metres, sd});
        };
    for (const Seen& g : segments) {
      if (!m[Index(g.from)] || !m[Index(g.to)]) continue;
      add(g.parameter,
          *kf.joints[Index(g.from)],
          *kf.joints[Index(g.to)],
          0.5 * (p[Index(g.from)].z() + p[Index(g.to)].z()),
          g.share);
    }
    if (m[Index(L::kLHip)] && m[Index(L::kRHip)] && m[Index(L::kChest)]) {
      add(kShapeWaist,
          0.5 * (*kf.joints[Index(L::kLHip)] + *kf.joints[Index(L::kRHip)]),
          *kf.joints[Index(L::kChest)],
          0.5 * (k.joint_position[Index(Part::kWaist)].z() + p[Index(L::kChest)].z()),
          1);
    }
  }
  return seen;
}

// A candidate change of depth side: which parts are mirrored through the image plane (their
// segment's depth negated about its middle's line of sight; the trunk parts' left-right line, or
// after kLean their segment: a lean toward or away from the camera).
using Flip = std::vector<Part>;
constexpr Part kLean = static_cast<Part>(-1);

std::vector<Flip> Flips() {
  std::vector<Flip> flips = {{Part::kWaist},
                             {Part::kChest},
                             {Part::kWaist, Part::kChest},
                             {kLean, Part::kWaist},
                             {kLean, Part::kChest},
                             {kLean, Part::kWaist, Part::kChest},
                             {Part::kNeck},
                             {Part::kHead},
                             {Part::kNeck, Part::kHead}};
  for (Part upper : kLimbs) {
    const Part lower = PartAt(Index(upper) + 1), end = PartAt(Index(upper) + 2);
    flips.push_back({upper});
    flips.push_back({lower});
    flips.push_back({upper, lower});
    flips.push_back({end});
  }
  return flips;
}

// Returns `pose` with `part` mirrored through the image plane, every other part's camera-frame
// rotation kept; nullopt where `part` is within kMinDepthRad of the plane. `lean`: the trunk part's
// segment, not its left-right line.
std::optional<BodyPose> Mirrored(const BodyModel& model,
                                 const BodyPose& pose,
                                 Part part,
                                 bool lean = false) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Eigen::Matrix3d w = CameraRotations(pose)[Index(part)];
  const bool trunk = !lean && (part == Part::kWaist || part == Part::kChest);
  const Eigen::Vector3d a = k.joint_position[Index(part)];
  const Eigen::Vector3d b =
      trunk ? Eigen::Vector3d(a + w.col(0)) : k.ToCamera(part, model.end_in_part(part));
  const Eigen::Vector3d ray = (trunk ? a : Eigen::Vector3d(0.5 * (a + b))).normalized();
  const Eigen::Vector3d d0 = (b - a).normalized();
  if (std::abs(d0.dot(ray)) < std::sin(kMinDepthRad)) return std::nullopt;
  const Eigen::Vector3d d1 = d0 - 2 * d0.dot(ray) * ray;
  if (!trunk) {
    return WithCameraRotation(
        pose, part, Eigen::Quaterniond::FromTwoVectors(d0, d1).toRotationMatrix() * w);
  }
  // The trunk turns about its own vertical axis: x (left) mirrored, y (down) kept orthogonal.
  Eigen::Matrix3d r;
  r.col(0) = d1;
  r.col(1) = (w.col(1) - w.col(1).dot(d1) * d1).normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  return WithCameraRotation(pose, part, r);
}

// Half the squared turns (radians, times kContinuityPxPerRad) of each part relative to its parent
// between `pose` and the neighbouring keyframes' poses, weighted by how near they are.
double ContinuityCost(const BodyPose& pose,
                      int frame,
                      const std::vector<std::pair<int, BodyPose>>& neighbours) {
  double cost = 0;
  for (const auto& [other_frame, other] : neighbours) {
    const double weight = 1.0 / (1.0 + std::abs(other_frame - frame) / kContinuityFrames);
    for (int p = 1; p < kNumParts; ++p) {
      const double angle = pose.rotation[p].angularDistance(other.rotation[p]);
      cost += 0.5 * weight * std::pow(kContinuityPxPerRad * angle, 2);
    }
  }
  return cost;
}

// Step 3: for keyframe `i`, tries each Flip (hinted parts keep their side) and keeps the one that
// lowers the cost most (the keyframe's residuals with the shape held, plus continuity with the
// neighbouring keyframes), until none does.
void ChooseDepthSides(double height_m,
                      const PinholeCamera& camera,
                      const KeysFile& keys,
                      const std::vector<Measured>& measured,
                      const Shape& shape,
                      int i,
                      int max_iterations,
                      std::vector<KeyframeState>* states,
                      std::array<std::optional<double>, kNumParts>* margins = nullptr) {
  const BodyModel model(DimensionsFromShape(shape.data(), height_m));
  const Keyframe& keyframe = keys.keyframes[i];
  const KeyframeInput in{&keyframe, &measured[i]};
  auto pose_of = [](const KeyframeState& s) {
    return PoseFromParameters(s.root.data(), s.rotation.data(), FacingRotation(s.facing));
  };
  std::vector<std::pair<int, BodyPose>> neighbours;
  for (int j : {i - 1, i + 1}) {
    if (j >= 0 && j < static_cast<int>(states->size()))
      neighbours.emplace_back(keys.keyframes[j].frame, pose_of((*states)[j]));
  }
  KeyframeState best = (*states)[i];
  double best_cost =
      KeyframeCost(height_m, camera, in, keys.exclude, shape, &best, max_iterations) +
      ContinuityCost(pose_of(best), keyframe.frame, neighbours);
  const std::vector<Flip> flips = Flips();
  const int trial_iterations = std::min(max_iterations, kTrialIterations);
  const int num_flips = static_cast<int>(flips.size());
  // Every flip of `best` is tried, the even ones and the odd ones on two threads; the choice is
  // made in flip order afterwards, as one thread would.
  std::vector<std::optional<KeyframeState>> candidates(num_flips);
  std::vector<double> costs(num_flips, 0);
  const auto try_flips = [&](int first) {
    for (int f = first; f < num_flips; f += 2) {
      const Flip& flip = flips[f];
      std::optional<BodyPose> pose = pose_of(best);
      const bool lean = flip.front() == kLean;
      for (Part part : flip) {
        if (part == kLean) continue;
        if (Excluded(keys.exclude, part) || (!lean && keyframe.depth[Index(part)])) pose.reset();
        if (pose) pose = Mirrored(model, *pose, part, lean);
      }
      candidates[f].reset();
      if (!pose) continue;
      KeyframeState candidate = StateFromPose(*pose, best.facing);
      costs[f] =
          KeyframeCost(height_m, camera, in, keys.exclude, shape, &candidate, trial_iterations) +
          ContinuityCost(pose_of(candidate), keyframe.frame, neighbours);
      candidates[f] = candidate;
    }
  };
  bool settled = false;  // candidates hold the flips of the final `best`
  for (int round = 0; round < kMaxRounds; ++round) {
    RunAtOnce([&] { try_flips(0); }, [&] { try_flips(1); });
    KeyframeState round_best = best;
    double round_cost = best_cost;
    for (int f = 0; f < num_flips; ++f) {
      if (candidates[f] && costs[f] < round_cost - kMinGain) {
        round_cost = costs[f];
        round_best = *candidates[f];
      }
    }
    if (round_cost >= best_cost - kMinGain) {
      settled = true;
      break;
    }
    best = round_best;
    best_cost = round_cost;
  }
  if (margins) {
    // What turning each part alone to its other side costs (a trial solve: at most that much).
    if (!settled) RunAtOnce([&] { try_flips(0); }, [&] { try_flips(1); });
    margins->fill(std::nullopt);
    for (int f = 0; f < num_flips; ++f)
      if (flips[f].size() == 1 && candidates[f])
        (*margins)[Index(flips[f].front())] = std::max(0.0, costs[f] - best_cost);
  }
  (*states)[i] = best;
}

// Which way each part's segment points in depth in `pose`, where it leaves the plane.
std::array<std::optional<DepthHint>, kNumParts> DepthSides(const BodyModel& model,
                                                           const BodyPose& pose) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  std::array<std::optional<DepthHint>, kNumParts> sides;
  for (int p = 0; p < kNumParts; ++p) {
    const double sine = DepthSine(model, k, PartAt(p));
    if (std::abs(sine) > std::sin(kDepthShownRad))
      sides[p] = sine > 0 ? DepthHint::kAway : DepthHint::kToward;
  }
  return sides;
}

}  // namespace

KeyframeFit FitKeyframes3d(const KeysFile& keys,
                           const PinholeCamera& camera,
                           const std::vector<Measured>& measured,
                           const std::vector<KeyframeState>& planar,
                           const KeyframeFitOptions& options) {
  const double height_m = options.nominal_height_m;
  const int n = static_cast<int>(keys.keyframes.size());
  Shape shape{};
  const BodyModel prior_model(DimensionsFromShape(shape.data(), height_m));
  std::vector<KeyframeState> states(n);
  for (int i = 0; i < n; ++i) {
    const KeyframeState& s = planar[i];
    const BodyPose start = DepthsFromForeshortening(
        prior_model,
        camera,
        keys.keyframes[i],
        measured[i],
        keys.exclude,
        PoseFromParameters(s.root.data(), s.rotation.data(), FacingRotation(s.facing)));
    states[i] = StateFromPose(start, s.facing);
  }
  const ShapeBelief prior = PriorBelief();
  // The poses with the prior's lengths and their depth sides, then the lengths the keyframes show
  // at those depths, the poses with them, and the sides again.
  for (int i = 0; i < n; ++i)
    FitPose(height_m, camera, keys, measured, shape, i, options.max_iterations, &states[i]);
  for (int i = 0; i < n; ++i)
    ChooseDepthSides(height_m, camera, keys, measured, shape, i, options.max_iterations, &states);
  ShapeBelief belief = prior;
  std::vector<std::array<std::optional<double>, kNumParts>> margins(n);
  for (int round = 0; round < 2; ++round) {
    belief = PosteriorBelief(
        SeenLengthsOf(height_m, camera, keys, measured, shape, states), prior, height_m);
    FitTogether3d(
        height_m, camera, keys, measured, belief, options.max_iterations, &shape, &states);
    for (int i = 0; i < n; ++i) {
      ChooseDepthSides(height_m,
                       camera,
                       keys,
                       measured,
                       shape,
                       i,
                       options.max_iterations,
                       &states,
                       round == 1 ? &margins[i] : nullptr);
    }
  }
  FitTogether3d(height_m, camera, keys, measured, belief, options.max_iterations, &shape, &states);

  KeyframeFit fit;
  double scale = 1;
  fit.dimensions = ScaledToHeight(DimensionsFromShape(shape.data(), height_m), height_m, &scale);
  const BodyDimensions proportions = BodyDimensions::ForHeight(height_m);
  fit.dimensions.radius_start = proportions.radius_start;
  fit.dimensions.radius_end = proportions.radius_end;
  const BodyModel model(fit.dimensions);
  double sum_sq = 0;
  int total = 0;
  for (int i = 0; i < n; ++i) {
    Reprojection reprojection;
    FittedKeyframe kf = FittedKeyframeOf(model,
                                         camera,
                                         keys.keyframes[i],
                                         measured[i],
                                         keys.exclude,
                                         states[i],
                                         scale,
                                         &reprojection);
    kf.depth = DepthSides(model, kf.pose);
    for (int p = 0; p < kNumParts; ++p) {
      if (!kf.depth[p] || keys.keyframes[i].depth[p]) continue;
      kf.depth_margin[p] = margins[i][p];
      kf.depth_guess[p] = !margins[i][p] || DepthSideIsAGuess(*margins[i][p], kf.rms_px);
    }
    fit.keyframes.push_back(kf);
    sum_sq += reprojection.sum_sq_px2;
    total += reprojection.count;
  }
  fit.rms_px = std::sqrt(sum_sq / total);
  return fit;
}

}  // namespace vmocap::keyframe_internal
