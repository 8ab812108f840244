// EstimateGround: a robust, prior-regularised floor plane through the resting feet; the tilt and
// scene-frame conversions around it.
#include "vmocap/world/ground.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// The heel sits this fraction of the ankle-to-toe length behind the ankle, on the sole (the toe
// landmark's level): about where a shoe's heel is.
constexpr double kHeelBehindAnkle = 0.25;

double Median(std::vector<double> values) {
  VMOCAP_CHECK(!values.empty());
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

// The floor as y = a x + b z + c in the camera frame (y down): up is (a, -1, b) normalised.
struct FloorPlane {
  double a = 0, b = 0, c = 0;
  Eigen::Vector3d Normal() const { return Eigen::Vector3d(a, -1, b).normalized(); }
  double Residual(const Eigen::Vector3d& p) const { return p.y() - (a * p.x() + b * p.z() + c); }
};

// Per frame, the foot points within `band` of the lowest along `up` that rest (move slowly along
// the floor): a flat foot gives both its points, and a wrong `up` does not pick one of them alone.
std::vector<Eigen::Vector3d> RestingPoints(const std::vector<std::array<Eigen::Vector3d, 4>>& feet,
                                           const Eigen::Vector3d& up,
                                           double fps,
                                           double rest_speed_mps,
                                           double band) {
  const int n = static_cast<int>(feet.size());
  std::vector<Eigen::Vector3d> resting;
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
      if (speed <= rest_speed_mps) resting.push_back(feet[i][k]);
    }
  }
  return resting;
}

}  // namespace

void GroundOptions::Check() const {
  VMOCAP_CHECK(rest_speed_mps > 0) << "rest_speed_mps " << rest_speed_mps;
  VMOCAP_CHECK(scatter_m > 0) << "scatter_m " << scatter_m;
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

  // Priors on the slopes (a = -tan(roll), b = -tan(pitch) / cos(roll)): a level camera; a given
  // tilt is held fixed. (The trunk's image direction is no roll prior: people lean.)
  const CameraTilt prior = given ? *given : CameraTilt{0, 0};
  const Eigen::Vector3d up0 = UpFromTilt(prior);
  FloorPlane plane{up0.x() / -up0.y(), up0.z() / -up0.y(), 0};
  const double a0 = plane.a, b0 = plane.b;
  std::vector<Eigen::Vector3d> resting =
      RestingPoints(feet, plane.Normal(), fps, options.rest_speed_mps, options.scatter_m);
  if (resting.empty()) resting = RestingPoints(feet, plane.Normal(), fps, HUGE_VAL, 0);
  {
    std::vector<double> offsets;
    for (const Eigen::Vector3d& p : resting)
      offsets.push_back(p.y() - plane.a * p.x() - plane.b * p.z());
    plane.c = Median(offsets);
  }
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    const double s2 = options.scatter_m * options.scatter_m;
    for (const Eigen::Vector3d& p : resting) {
      const double e = plane.Residual(p);
      const double w = 1 / (1 + e * e / s2) / s2;  // Cauchy
      const Eigen::Vector3d row(p.x(), p.z(), 1);
      normal += w * row * row.transpose();
      rhs += w * row * p.y();
    }
    if (given) {
      plane.c = (rhs(2) - normal(2, 0) * a0 - normal(2, 1) * b0) / normal(2, 2);
    } else {
      const double wa = 1 / (options.roll_prior_rad * options.roll_prior_rad);
      const double wb = 1 / (options.pitch_prior_rad * options.pitch_prior_rad);
      normal(0, 0) += wa;
      rhs(0) += wa * a0;
      normal(1, 1) += wb;
      rhs(1) += wb * b0;
      const Eigen::Vector3d x = normal.ldlt().solve(rhs);
      plane = {x(0), x(1), x(2)};
    }
    if (iteration + 1 < options.iterations) {
      std::vector<Eigen::Vector3d> again =
          RestingPoints(feet, plane.Normal(), fps, options.rest_speed_mps, options.scatter_m);
      if (!again.empty()) resting = std::move(again);
    }
  }

  Ground ground;
  ground.up_camera = plane.Normal();
  ground.camera_height_m = plane.c * -ground.up_camera.y();
  ground.tilt = given ? *given : TiltFromUp(ground.up_camera);
  ground.tilt_given = given.has_value();
  ground.supports = static_cast<int>(resting.size());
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
