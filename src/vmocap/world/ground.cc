// EstimateGround: a robust, prior-regularised floor through the resting feet, each weighed by its
// scatter along the floor's normal; the tilt and scene-frame conversions around it.
#include "vmocap/world/ground.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <utility>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// The heel sits this fraction of the ankle-to-toe length behind the ankle, on the sole (the toe
// landmark's level): about where a shoe's heel is.
constexpr double kHeelBehindAnkle = 0.25;

// Per frame, the foot points within `band` of the lowest along `up` that rest (move slowly along
// the floor): a flat foot gives both its points, and a wrong `up` does not pick one of them alone.
// `runs`, when given, receives how many independent stretches the four points rest in: each run of
// consecutive resting frames counts once per `run_frames` frames of it (begun).
std::vector<Eigen::Vector3d> RestingPoints(const std::vector<std::array<Eigen::Vector3d, 4>>& feet,
                                           const Eigen::Vector3d& up,
                                           double fps,
                                           double rest_speed_mps,
                                           double band,
                                           int* runs = nullptr,
                                           int run_frames = 1) {
  const int n = static_cast<int>(feet.size());
  std::vector<Eigen::Vector3d> resting;
  std::array<int, 4> run_length{};
  if (runs) *runs = 0;
  for (int i = 0; i < n; ++i) {
    double lowest = HUGE_VAL;
    for (int k = 0; k < 4; ++k) lowest = std::min(lowest, up.dot(feet[i][k]));
    for (int k = 0; k < 4; ++k) {
      bool rests = up.dot(feet[i][k]) <= lowest + band;
      if (rests && n > 1) {
        const int before = std::max(0, i - 1), after = std::min(n - 1, i + 1);
        Eigen::Vector3d d = (feet[after][k] - feet[before][k]) / (after - before);
        d -= up.dot(d) * up;
        rests = d.norm() * fps <= rest_speed_mps;
      }
      if (rests) resting.push_back(feet[i][k]);
      if (runs && rests && run_length[k] % run_frames == 0) ++*runs;
      run_length[k] = rests ? run_length[k] + 1 : 0;
    }
  }
  return resting;
}

// The floor's fit to the resting points for one tilt: each point's distance from the floor along
// `up`, weighed by its own scatter in that direction (scatter_m across its ray, depth_scatter_m
// along it: a pose from one view errs along the rays far more than across them, and a plain plane
// fit through such points tilts toward the rays, looking up; docs/experiments/world.md#W6). The
// camera's height is the weighted mean; the cost a robust (Cauchy) sum plus the tilt's priors.
constexpr int kHeightRounds = 3;
struct FloorFit {
  double camera_height_m = 0;
  double cost = HUGE_VAL;
};
// At most this many resting points take part in the search for the tilt (every k-th of more:
// thousands of frames' feet say no more about two angles than a few thousand).
constexpr size_t kMaxSearchPoints = 2000;

// The resting points (every `stride`-th of `all`) and their rays' directions (unit).
struct Resting {
  std::vector<Eigen::Vector3d> points, rays;
  explicit Resting(const std::vector<Eigen::Vector3d>& all, size_t stride = 1) {
    for (size_t i = 0; i < all.size(); i += stride) {
      points.push_back(all[i]);
      rays.push_back(all[i].normalized());
    }
  }
};

FloorFit FitAtTilt(const Resting& resting, const CameraTilt& tilt, const GroundOptions& options) {
  const Eigen::Vector3d up = UpFromTilt(tilt);
  const size_t n = resting.points.size();
  const double across = options.scatter_m * options.scatter_m;
  const double along = options.depth_scatter_m * options.depth_scatter_m;
  std::vector<double> variance(n), distance(n);
  double sum_w = 0, sum_wd = 0;
  for (size_t i = 0; i < n; ++i) {
    const double slant = up.dot(resting.rays[i]);
    variance[i] = across + along * slant * slant;
    distance[i] = -up.dot(resting.points[i]);  // below the camera
    sum_w += 1 / variance[i];
    sum_wd += distance[i] / variance[i];
  }
  FloorFit fit;
  fit.camera_height_m = sum_wd / sum_w;
  for (int round = 0; round < kHeightRounds; ++round) {  // the robust mean (Cauchy weights)
    sum_w = sum_wd = 0;
    for (size_t i = 0; i < n; ++i) {
      const double e = distance[i] - fit.camera_height_m;
      const double w = 1 / (variance[i] + e * e);
      sum_w += w;
      sum_wd += w * distance[i];
    }
    fit.camera_height_m = sum_wd / sum_w;
  }
  fit.cost = std::pow(tilt.pitch_rad / options.pitch_prior_rad, 2) +
             std::pow(tilt.roll_rad / options.roll_prior_rad, 2);
  for (size_t i = 0; i < n; ++i) {
    const double e = distance[i] - fit.camera_height_m;
    fit.cost += std::log1p(e * e / variance[i]);
  }
  return fit;
}

// The tilt of least FitAtTilt cost, searched on grids of pitch and roll around `start`, each finer
// than the last (a deterministic search of two angles that no local minimum traps); `coarse`: from
// the widest grid (60 degrees of pitch, 15 of roll either way, 2-degree steps), else from the
// second.
CameraTilt BestTilt(const Resting& resting,
                    const CameraTilt& start,
                    bool coarse,
                    const GroundOptions& options) {
  constexpr double kDeg = std::numbers::pi / 180;
  struct Grid {
    double pitch_half, roll_half, step;
  };
  constexpr Grid kGrids[] = {{60 * kDeg, 15 * kDeg, 2 * kDeg},
                             {2 * kDeg, 2 * kDeg, 0.2 * kDeg},
                             {0.2 * kDeg, 0.2 * kDeg, 0.02 * kDeg}};
  CameraTilt best = start;
  for (const Grid& grid : std::span(kGrids).subspan(coarse ? 0 : 1)) {
    const CameraTilt centre = best;
    double least = HUGE_VAL;
    const int np = static_cast<int>(std::lround(grid.pitch_half / grid.step));
    const int nr = static_cast<int>(std::lround(grid.roll_half / grid.step));
    for (int i = -np; i <= np; ++i) {
      for (int j = -nr; j <= nr; ++j) {
        const CameraTilt tilt{centre.pitch_rad + i * grid.step, centre.roll_rad + j * grid.step};
        const double cost = FitAtTilt(resting, tilt, options).cost;
        if (cost < least) {
          least = cost;
          best = tilt;
        }
      }
    }
  }
  return best;
}

// A resting foot point's error is taken as the same over this long (seconds): its pose changes
// little within it.
constexpr double kIndependentS = 0.25;

// The tilt's standard deviations at `tilt` (the least FitAtTilt cost): from the cost's curvature
// (the cost is about -2 log of the posterior, so the covariance is twice the inverse Hessian), its
// data term taken as one independent point per resting run of a foot point rather than per frame
// (a foot resting for a second errs the same way in each of its frames), numerically.
std::pair<double, double> TiltSd(const Resting& resting,
                                 const CameraTilt& tilt,
                                 double runs,
                                 const GroundOptions& options) {
  constexpr double kStep = 0.002;  // radians
  const double share = std::min(1.0, runs / std::max<double>(1, resting.points.size()));
  const auto cost = [&](double dp, double dr) {
    const CameraTilt t{tilt.pitch_rad + dp, tilt.roll_rad + dr};
    const double prior = std::pow(t.pitch_rad / options.pitch_prior_rad, 2) +
                         std::pow(t.roll_rad / options.roll_prior_rad, 2);
    return share * (FitAtTilt(resting, t, options).cost - prior) + prior;
  };
  const double c0 = cost(0, 0), h2 = kStep * kStep;
  const double hpp = (cost(kStep, 0) - 2 * c0 + cost(-kStep, 0)) / h2;
  const double hrr = (cost(0, kStep) - 2 * c0 + cost(0, -kStep)) / h2;
  const double hpr =
      (cost(kStep, kStep) - cost(kStep, -kStep) - cost(-kStep, kStep) + cost(-kStep, -kStep)) /
      (4 * h2);
  const double det = hpp * hrr - hpr * hpr;
  if (!(det > 0) || !(hpp > 0) || !(hrr > 0))  // not a minimum: the priors' spread
    return {options.pitch_prior_rad, options.roll_prior_rad};
  return {std::sqrt(2 * hrr / det), std::sqrt(2 * hpp / det)};
}

}  // namespace

void GroundOptions::Check() const {
  VMOCAP_CHECK(rest_speed_mps > 0) << "rest_speed_mps " << rest_speed_mps;
  VMOCAP_CHECK(scatter_m > 0) << "scatter_m " << scatter_m;
  VMOCAP_CHECK(depth_scatter_m > 0) << "depth_scatter_m " << depth_scatter_m;
  VMOCAP_CHECK(pitch_prior_rad > 0) << "pitch_prior_rad " << pitch_prior_rad;
  VMOCAP_CHECK(roll_prior_rad > 0) << "roll_prior_rad " << roll_prior_rad;
  VMOCAP_CHECK(iterations >= 1) << "iterations " << iterations;
}

Eigen::Vector3d UpFromTilt(const CameraTilt& tilt) {
  const double cp = std::cos(tilt.pitch_rad), sp = std::sin(tilt.pitch_rad);
  const double cr = std::cos(tilt.roll_rad), sr = std::sin(tilt.roll_rad);
  return {-sr * cp, -cr * cp, -sp};
}

CameraTilt TiltFromUp(const Eigen::Vector3d& up_camera) {
  VMOCAP_CHECK(up_camera.norm() > 0);
  const Eigen::Vector3d u = up_camera.normalized();
  return {std::asin(std::clamp(-u.z(), -1.0, 1.0)), std::atan2(-u.x(), -u.y())};
}

LandmarkAnchor FootPointAnchor(const BodyModel& model, int index) {
  VMOCAP_CHECK(index >= 0 && index < 4) << index;
  const bool left = index < 2;
  if (index % 2 == 1) return model.anchor(left ? Landmark::kLToe : Landmark::kRToe);
  const BodyDimensions& d = model.dimensions();
  return {left ? Part::kLFoot : Part::kRFoot,
          Eigen::Vector3d(0, d.foot_drop, kHeelBehindAnkle * d.foot_length)};
}

std::array<Eigen::Vector3d, 4> FootPoints(const BodyModel& model,
                                          const BodyKinematics& kinematics) {
  std::array<Eigen::Vector3d, 4> points;
  for (int k = 0; k < 4; ++k) {
    const LandmarkAnchor anchor = FootPointAnchor(model, k);
    points[k] = kinematics.ToCamera(anchor.part, anchor.point_in_part);
  }
  return points;
}

Ground EstimateGround(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      const std::optional<CameraTilt>& given,
                      const GroundOptions& options) {
  options.Check();
  VMOCAP_CHECK(!poses.empty() && fps > 0) << poses.size() << " poses at " << fps << " fps";
  std::vector<std::array<Eigen::Vector3d, 4>> feet(poses.size());
  BodyKinematics k;
  for (size_t i = 0; i < poses.size(); ++i) {
    ForwardKinematics(model, poses[i], &k);
    feet[i] = FootPoints(model, k);
  }

  // The resting points of a level camera (or the given tilt), then of each tilt found.
  CameraTilt tilt = given ? *given : CameraTilt{0, 0};
  std::vector<Eigen::Vector3d> resting =
      RestingPoints(feet, UpFromTilt(tilt), fps, options.rest_speed_mps, options.scatter_m);
  if (resting.empty()) resting = RestingPoints(feet, UpFromTilt(tilt), fps, HUGE_VAL, 0);
  for (int iteration = 0; iteration < options.iterations && !given; ++iteration) {
    const size_t stride = (resting.size() + kMaxSearchPoints - 1) / kMaxSearchPoints;
    tilt = BestTilt(Resting(resting, stride), tilt, iteration == 0, options);
    if (iteration + 1 < options.iterations) {
      std::vector<Eigen::Vector3d> again =
          RestingPoints(feet, UpFromTilt(tilt), fps, options.rest_speed_mps, options.scatter_m);
      if (!again.empty()) resting = std::move(again);
    }
  }
  const Eigen::Vector3d up = UpFromTilt(tilt);
  const Resting final_points(resting);
  const double camera_height = FitAtTilt(final_points, tilt, options).camera_height_m;
  std::pair<double, double> sd{0, 0};
  if (!given) {
    int runs = 0;
    const int run_frames = std::max(1, static_cast<int>(std::lround(kIndependentS * fps)));
    RestingPoints(feet, up, fps, options.rest_speed_mps, options.scatter_m, &runs, run_frames);
    sd = TiltSd(final_points, tilt, runs, options);
  }

  Ground ground;
  ground.up_camera = up;
  ground.camera_height_m = camera_height;
  ground.tilt = given ? *given : TiltFromUp(ground.up_camera);
  ground.tilt_given = given.has_value();
  ground.supports = static_cast<int>(resting.size());
  ground.pitch_sd_rad = sd.first;
  ground.roll_sd_rad = sd.second;
  return ground;
}

Eigen::Isometry3d SceneFromCamera(const Ground& ground, const Eigen::Vector3d& origin_camera) {
  const Eigen::Vector3d& up = ground.up_camera;
  // Forward: the optical axis along the floor (the camera's y axis for a camera looking straight
  // down, where the optical axis has no horizontal part).
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ() - up.z() * up;
  if (forward.norm() < 1e-9) forward = Eigen::Vector3d::UnitY() - up.y() * up;
  forward.normalize();
  const Eigen::Vector3d right = forward.cross(up);
  Eigen::Matrix3d rotation;
  rotation.row(0) = right.transpose();
  rotation.row(1) = -up.transpose();
  rotation.row(2) = forward.transpose();
  const Eigen::Vector3d origin_on_floor = origin_camera - ground.Height(origin_camera) * up;
  Eigen::Isometry3d scene_from_camera = Eigen::Isometry3d::Identity();
  scene_from_camera.linear() = rotation;
  scene_from_camera.translation() = -rotation * origin_on_floor;
  return scene_from_camera;
}

Eigen::Matrix3d WorldFromSceneRotation() {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return r;
}

}  // namespace vmocap
