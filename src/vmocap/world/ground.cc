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

// The resting foot points of a clip: camera-frame positions, their rays' directions (unit) and
// their frames.
struct Resting {
  std::vector<Eigen::Vector3d> points, rays;
  std::vector<int> frames;

  void Add(const Eigen::Vector3d& p, int frame) {
    points.push_back(p);
    rays.push_back(p.normalized());
    frames.push_back(frame);
  }
  // The points of every `stride`-th frame that has any (all of a frame's points, both feet).
  Resting Thinned(int stride) const {
    if (stride <= 1) return *this;
    Resting out;
    int frame_count = -1, last = -1;
    for (size_t i = 0; i < points.size(); ++i) {
      if (frames[i] != last) ++frame_count, last = frames[i];
      if (frame_count % stride == 0) out.Add(points[i], frames[i]);
    }
    return out;
  }
  // How many `bin_frames`-long stretches of the clip hold a resting point: the independent samples
  // (a pose's depth error, which all its foot points share, persists for a fraction of a second).
  int Bins(int bin_frames) const {
    int count = 0, last = -1;
    for (int f : frames) {
      if (f / bin_frames != last) ++count, last = f / bin_frames;
    }
    return count;
  }
  bool operator==(const Resting& other) const {
    return frames == other.frames && points == other.points;
  }
};

// Per frame, the foot points within `band` of the lowest along `up` that rest (move slowly along
// the floor): a flat foot gives both its points, and a wrong `up` does not pick one of them alone.
Resting RestingPoints(const std::vector<std::array<Eigen::Vector3d, 4>>& feet,
                      const Eigen::Vector3d& up,
                      double fps,
                      double rest_speed_mps,
                      double band) {
  const int n = static_cast<int>(feet.size());
  Resting resting;
  for (int i = 0; i < n; ++i) {
    double lowest = HUGE_VAL;
    for (int k = 0; k < 4; ++k) lowest = std::min(lowest, up.dot(feet[i][k]));
    for (int k = 0; k < 4; ++k) {
      if (up.dot(feet[i][k]) > lowest + band) continue;
      double speed = 0;
      if (n > 1) {
        const int before = std::max(0, i - 1), after = std::min(n - 1, i + 1);
        Eigen::Vector3d d = (feet[after][k] - feet[before][k]) / (after - before);
        d -= up.dot(d) * up;
        speed = d.norm() * fps;
      }
      if (speed <= rest_speed_mps) resting.Add(feet[i][k], i);
    }
  }
  return resting;
}

// Each resting point's variance along the floor's normal `up`, metres squared: scatter_m across its
// ray, depth_scatter_m along it (a pose from one view errs along the rays far more than across
// them, and a plain plane fit through such points tilts toward the rays, looking up;
// docs/experiments/world.md#W6).
double NormalVariance(const Eigen::Vector3d& up,
                      const Eigen::Vector3d& ray,
                      const GroundOptions& options) {
  const double slant = up.dot(ray);
  return options.scatter_m * options.scatter_m +
         options.depth_scatter_m * options.depth_scatter_m * slant * slant;
}

constexpr int kHeightRounds = 3;
struct FloorFit {
  double camera_height_m = 0;
  double cost = HUGE_VAL;
};

// The floor's fit to the resting points for one tilt: the camera's height, the mean of the points'
// distances below it along `up` weighed by NormalVariance (then Cauchy-reweighted), and the cost,
// the robust (Cauchy) sum of their squared distances from the floor over their variances plus the
// tilt's priors.
FloorFit FitAtTilt(const Resting& resting, const CameraTilt& tilt, const GroundOptions& options) {
  const Eigen::Vector3d up = UpFromTilt(tilt);
  const size_t n = resting.points.size();
  std::vector<double> variance(n), distance(n);
  double sum_w = 0, sum_wd = 0;
  for (size_t i = 0; i < n; ++i) {
    variance[i] = NormalVariance(up, resting.rays[i], options);
    distance[i] = -up.dot(resting.points[i]);  // below the camera
    sum_w += 1 / variance[i];
    sum_wd += distance[i] / variance[i];
  }
  FloorFit fit;
  fit.camera_height_m = sum_wd / sum_w;
  for (int round = 0; round < kHeightRounds; ++round) {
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

// The tilt of least FitAtTilt cost, searched on kGrids' grids of pitch and roll around `start`,
// coarse to fine (deterministic, and the wide first grid finds the basin); `coarse`: from the
// first grid, else from the second (a later round only refines).
CameraTilt BestTilt(const Resting& resting,
                    const CameraTilt& start,
                    bool coarse,
                    const GroundOptions& options) {
  constexpr double kDeg = std::numbers::pi / 180;
  struct Grid {
    double pitch_half, roll_half, step;
  };
  constexpr Grid kGrids[] = {{60 * kDeg, 16 * kDeg, 2 * kDeg},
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

// A round whose tilt moves less than this (radians, within the finest grids) and keeps the resting
// points ends the search.
constexpr double kSettledRad = 0.5 * std::numbers::pi / 180;

// At most this many resting points take part in the search for the tilt (the points of every k-th
// frame of more: thousands of frames' feet say no more of two angles than a few hundred frames').
constexpr size_t kMaxSearchPoints = 2000;
// A pose's depth error, which all its foot points share, is taken as the same over this long
// (seconds): the independent samples of the tilt's uncertainty.
constexpr double kIndependentS = 0.25;

// The tilt's standard deviations (pitch, roll) at `tilt` with the camera `height`: the Gauss-Newton
// information of the resting points' distances (pitch, roll and height; the Cauchy weights at the
// fit), scaled from one sample per point to one per kIndependentS of resting, plus the priors';
// the inverse's diagonal.
std::pair<double, double> TiltSd(const Resting& resting,
                                 const CameraTilt& tilt,
                                 double height,
                                 double fps,
                                 const GroundOptions& options) {
  const Eigen::Vector3d up = UpFromTilt(tilt);
  const double cp = std::cos(tilt.pitch_rad), sp = std::sin(tilt.pitch_rad);
  const double cr = std::cos(tilt.roll_rad), sr = std::sin(tilt.roll_rad);
  const Eigen::Vector3d dup_dpitch(sr * sp, cr * sp, -cp), dup_droll(-cr * cp, sr * cp, 0);
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < resting.points.size(); ++i) {
    const Eigen::Vector3d& p = resting.points[i];
    const double v = NormalVariance(up, resting.rays[i], options);
    const double e = -up.dot(p) - height;
    const Eigen::Vector3d g(-dup_dpitch.dot(p), -dup_droll.dot(p), -1);
    information += g * g.transpose() / (v + e * e);
  }
  const int bin_frames = std::max(1, static_cast<int>(std::lround(kIndependentS * fps)));
  information *=
      static_cast<double>(resting.Bins(bin_frames)) / std::max<double>(1, resting.points.size());
  information(0, 0) += 1 / (options.pitch_prior_rad * options.pitch_prior_rad);
  information(1, 1) += 1 / (options.roll_prior_rad * options.roll_prior_rad);
  information(2, 2) += 1e-12;  // no points: the height unknown, the tilt its priors'
  const Eigen::Matrix3d covariance = information.inverse();
  return {std::sqrt(covariance(0, 0)), std::sqrt(covariance(1, 1))};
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

  // The resting points of a level camera (or the given tilt), then of each tilt found, until they
  // and the tilt settle (a later round searches near the last tilt only).
  CameraTilt tilt = given ? *given : CameraTilt{0, 0};
  Resting resting =
      RestingPoints(feet, UpFromTilt(tilt), fps, options.rest_speed_mps, options.scatter_m);
  if (resting.points.empty()) resting = RestingPoints(feet, UpFromTilt(tilt), fps, HUGE_VAL, 0);
  VMOCAP_CHECK(!resting.points.empty()) << "no foot point below " << poses.size() << " poses";
  for (int iteration = 0; iteration < options.iterations && !given; ++iteration) {
    const int stride =
        static_cast<int>((resting.points.size() + kMaxSearchPoints - 1) / kMaxSearchPoints);
    const CameraTilt before = tilt;
    tilt = BestTilt(resting.Thinned(stride), tilt, iteration == 0, options);
    const bool settled = iteration > 0 &&
                         std::abs(tilt.pitch_rad - before.pitch_rad) < kSettledRad &&
                         std::abs(tilt.roll_rad - before.roll_rad) < kSettledRad;
    Resting again =
        RestingPoints(feet, UpFromTilt(tilt), fps, options.rest_speed_mps, options.scatter_m);
    if (again.points.empty() || (settled && again == resting)) break;
    resting = std::move(again);
  }
  const Eigen::Vector3d up = UpFromTilt(tilt);
  const double camera_height = FitAtTilt(resting, tilt, options).camera_height_m;
  const std::pair<double, double> sd =
      given ? std::pair<double, double>{0, 0} : TiltSd(resting, tilt, camera_height, fps, options);

  Ground ground;
  ground.up_camera = up;
  ground.camera_height_m = camera_height;
  ground.tilt = tilt;
  ground.tilt_given = given.has_value();
  ground.supports = static_cast<int>(resting.points.size());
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
