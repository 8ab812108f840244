#include "vmocap/body/body_model.h"

#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

bool IsLeft(Part part) {
  switch (part) {
    case Part::kLUpperArm:
    case Part::kLForearm:
    case Part::kLHand:
    case Part::kLThigh:
    case Part::kLShin:
    case Part::kLFoot:
      return true;
    default:
      return false;
  }
}

// Rotation by the rotation vector `omega` (radians, axis * angle).
Eigen::Matrix3d ExpRotation(const Eigen::Vector3d& omega) {
  const double angle = omega.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
}

}  // namespace

BodyDimensions BodyDimensions::ForHeight(double height_m) {
  const double h = height_m;
  BodyDimensions d;
  d.waist = 0.130 * h;
  d.chest = 0.158 * h;
  d.neck = 0.052 * h;
  d.head = 0.130 * h;
  d.shoulder_half_width = 0.110 * h;
  d.shoulder_drop = 0.020 * h;
  d.hip_half_width = 0.055 * h;
  d.upper_arm = 0.186 * h;
  d.forearm = 0.146 * h;
  d.hand = 0.108 * h;
  d.thigh = 0.245 * h;
  d.shin = 0.246 * h;
  d.foot_length = 0.130 * h;
  d.foot_drop = 0.039 * h;
  auto set = [&](Part part, double sx, double sz, double ex, double ez) {
    d.radius_start[Index(part)] = Eigen::Vector2d(sx * h, sz * h);
    d.radius_end[Index(part)] = Eigen::Vector2d(ex * h, ez * h);
  };
  set(Part::kWaist, 0.085, 0.060, 0.080, 0.055);
  set(Part::kChest, 0.085, 0.060, 0.095, 0.055);
  set(Part::kNeck, 0.028, 0.028, 0.026, 0.026);
  set(Part::kHead, 0.048, 0.055, 0.048, 0.055);
  for (Part side : {Part::kLUpperArm, Part::kRUpperArm}) {
    const int i = Index(side);
    set(PartAt(i), 0.027, 0.027, 0.022, 0.022);      // upper arm
    set(PartAt(i + 1), 0.021, 0.021, 0.016, 0.016);  // forearm
    set(PartAt(i + 2), 0.022, 0.011, 0.018, 0.009);  // hand
  }
  for (Part side : {Part::kLThigh, Part::kRThigh}) {
    const int i = Index(side);
    set(PartAt(i), 0.046, 0.046, 0.031, 0.031);      // thigh
    set(PartAt(i + 1), 0.029, 0.029, 0.021, 0.021);  // shin
    set(PartAt(i + 2), 0.022, 0.020, 0.020, 0.012);  // foot
  }
  return d;
}

double BodyDimensions::Height() const {
  return waist + chest + neck + head + thigh + shin + foot_drop;
}

std::vector<std::pair<std::string, double>> BodyDimensions::Named() const {
  return {{"waist", waist},
          {"chest", chest},
          {"neck", neck},
          {"head", head},
          {"shoulder_half_width", shoulder_half_width},
          {"shoulder_drop", shoulder_drop},
          {"shoulder_back", shoulder_back},
          {"hip_half_width", hip_half_width},
          {"pelvis_rise", pelvis_rise},
          {"pelvis_back", pelvis_back},
          {"upper_arm", upper_arm},
          {"forearm", forearm},
          {"hand", hand},
          {"thigh", thigh},
          {"shin", shin},
          {"foot_length", foot_length},
          {"foot_drop", foot_drop},
          {"height", Height()}};
}

BodyModel::BodyModel(const BodyDimensions& d) : dimensions_(d) {
  for (double length : {d.waist,
                        d.chest,
                        d.neck,
                        d.head,
                        d.upper_arm,
                        d.forearm,
                        d.hand,
                        d.thigh,
                        d.shin,
                        d.foot_length}) {
    VMOCAP_CHECK(std::isfinite(length) && length > 0) << "segment length " << length;
  }
  auto set = [&](Part part, Eigen::Vector3d joint, Eigen::Vector3d end) {
    joint_in_parent_[Index(part)] = joint;
    end_in_part_[Index(part)] = end;
  };
  set(Part::kWaist, {0, 0, 0}, {0, -d.waist, 0});
  set(Part::kChest, {0, -d.waist, 0}, {0, -d.chest, 0});
  set(Part::kNeck, {0, -d.chest, 0}, {0, -d.neck, 0});
  set(Part::kHead, {0, -d.neck, 0}, {0, -d.head, 0});
  for (Part upper : {Part::kLUpperArm, Part::kRUpperArm}) {
    const double side = IsLeft(upper) ? 1.0 : -1.0;
    const int i = Index(upper);
    set(upper,
        {side * d.shoulder_half_width, -d.chest + d.shoulder_drop, d.shoulder_back},
        {0, d.upper_arm, 0});
    set(PartAt(i + 1), {0, d.upper_arm, 0}, {0, d.forearm, 0});
    set(PartAt(i + 2), {0, d.forearm, 0}, {0, d.hand, 0});
  }
  for (Part thigh : {Part::kLThigh, Part::kRThigh}) {
    const double side = IsLeft(thigh) ? 1.0 : -1.0;
    const int i = Index(thigh);
    set(thigh, {side * d.hip_half_width, 0, 0}, {0, d.thigh, 0});
    set(PartAt(i + 1), {0, d.thigh, 0}, {0, d.shin, 0});
    set(PartAt(i + 2), {0, d.shin, 0}, {0, d.foot_drop, -d.foot_length});
  }
  for (int i = 0; i < kNumParts; ++i) {
    std::vector<Part>& chain = chains_[i];
    for (std::optional<Part> p = PartAt(i); p; p = ParentOf(*p)) chain.insert(chain.begin(), *p);
  }
  // Landmarks at joints sit at part origins; landmarks at tips sit at segment ends.
  for (int i = 0; i < kNumParts; ++i) {
    const Part part = PartAt(i);
    if (auto l = LandmarkAtPartJoint(part)) anchors_[Index(*l)] = {part, Eigen::Vector3d::Zero()};
  }
  // The pelvis mark, offset from the Waist's origin (+0.0 when the offsets are 0).
  Eigen::Vector3d& pelvis = anchors_[Index(Landmark::kPelvis)].point_in_part;
  pelvis.y() -= d.pelvis_rise;
  pelvis.z() += d.pelvis_back;
  for (Part tip : {Part::kHead, Part::kLHand, Part::kRHand, Part::kLFoot, Part::kRFoot}) {
    anchors_[Index(*LandmarkAtPartEnd(tip))] = {tip, end_in_part_[Index(tip)]};
  }
}

std::array<Eigen::Quaterniond, kNumParts> BodyPose::IdentityRotations() {
  std::array<Eigen::Quaterniond, kNumParts> r;
  r.fill(Eigen::Quaterniond::Identity());
  return r;
}

void ForwardKinematics(const BodyModel& model, const BodyPose& pose, BodyKinematics* kinematics) {
  BodyKinematics& k = *kinematics;
  k.camera_from_part[0] = pose.rotation[0].toRotationMatrix();
  k.joint_position[0] = pose.root_position;
  for (int i = 1; i < kNumParts; ++i) {  // parents precede children in Part order
    const int p = Index(*ParentOf(PartAt(i)));
    k.joint_position[i] =
        k.joint_position[p] + k.camera_from_part[p] * model.joint_in_parent(PartAt(i));
    k.camera_from_part[i] = k.camera_from_part[p] * pose.rotation[i].toRotationMatrix();
  }
}

Landmarks3d LandmarkPositions(const BodyModel& model, const BodyKinematics& kinematics) {
  Landmarks3d out;
  for (int l = 0; l < kNumLandmarks; ++l) {
    const LandmarkAnchor& a = model.anchor(LandmarkAt(l));
    out[l] = kinematics.ToCamera(a.part, a.point_in_part);
  }
  return out;
}

std::array<Eigen::Vector2d, kNumLandmarks> LandmarkPixels(const BodyModel& model,
                                                          const PinholeCamera& camera,
                                                          const BodyPose& pose) {
  BodyKinematics kinematics;
  ForwardKinematics(model, pose, &kinematics);
  const Landmarks3d positions = LandmarkPositions(model, kinematics);
  std::array<Eigen::Vector2d, kNumLandmarks> pixels;
  for (int l = 0; l < kNumLandmarks; ++l) pixels[l] = camera.Project(positions[l]);
  return pixels;
}

std::array<double, kNumLandmarks> LandmarkDistancesPx(const BodyModel& model,
                                                      const PinholeCamera& camera,
                                                      const BodyPose& a,
                                                      const BodyPose& b) {
  const auto pa = LandmarkPixels(model, camera, a), pb = LandmarkPixels(model, camera, b);
  std::array<double, kNumLandmarks> d;
  for (int l = 0; l < kNumLandmarks; ++l) d[l] = (pa[l] - pb[l]).norm();
  return d;
}

DofMask DofMask::Full3d() {
  DofMask mask;
  mask.root_translation = {true, true, true};
  for (auto& r : mask.rotation) r = {true, true, true};
  return mask;
}

DofMask DofMask::Planar() {
  DofMask mask;
  mask.root_translation = {true, true, false};
  for (auto& r : mask.rotation) r = {false, false, true};
  return mask;
}

DofMask& DofMask::Freeze(Part part) {
  rotation[Index(part)] = {false, false, false};
  return *this;
}

PoseParameterization::PoseParameterization(const DofMask& mask) : mask_(mask) {
  for (int a = 0; a < 3; ++a) {
    translation_column_[a] = mask.root_translation[a] ? num_parameters_++ : -1;
  }
  for (int i = 0; i < kNumParts; ++i) {
    for (int a = 0; a < 3; ++a)
      rotation_column_[i][a] = mask.rotation[i][a] ? num_parameters_++ : -1;
  }
}

BodyPose PoseParameterization::Apply(const BodyPose& pose, const Eigen::VectorXd& x) const {
  VMOCAP_CHECK(x.size() == num_parameters_)
      << "expected " << num_parameters_ << " got " << x.size();
  BodyPose out = pose;
  for (int a = 0; a < 3; ++a) {
    if (translation_column_[a] >= 0) out.root_position[a] += x[translation_column_[a]];
  }
  // Rotating part i's subtree by R about its joint (camera axes) changes only its parent_from_part:
  // camera_from_part' = R camera_from_part, so parent_from_part' = camera_from_parent^T R
  // camera_from_part. Ancestors are updated first; camera_from_parent is the updated one.
  std::array<Eigen::Matrix3d, kNumParts> camera_from_part;
  for (int i = 0; i < kNumParts; ++i) {
    const std::optional<Part> parent = ParentOf(PartAt(i));
    const Eigen::Matrix3d parent_rotation =
        parent ? camera_from_part[Index(*parent)] : Eigen::Matrix3d::Identity();
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) {
      if (rotation_column_[i][a] >= 0) omega[a] = x[rotation_column_[i][a]];
    }
    camera_from_part[i] = parent_rotation * out.rotation[i].toRotationMatrix();
    if (!omega.isZero(0)) {
      camera_from_part[i] = ExpRotation(omega) * camera_from_part[i];
      out.rotation[i] =
          Eigen::Quaterniond(parent_rotation.transpose() * camera_from_part[i]).normalized();
    }
  }
  return out;
}

void PoseParameterization::PointJacobian(
    const BodyModel& model,
    const BodyKinematics& kinematics,
    Part part,
    const Eigen::Vector3d& point,
    Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian) const {
  jacobian.setZero();
  for (int a = 0; a < 3; ++a) {
    if (translation_column_[a] >= 0) jacobian(a, translation_column_[a]) = 1.0;
  }
  for (Part j : model.chain(part)) {
    const Eigen::Vector3d lever = point - kinematics.joint_position[Index(j)];
    for (int a = 0; a < 3; ++a) {
      const int c = rotation_column_[Index(j)][a];
      if (c >= 0) jacobian.col(c) = Eigen::Vector3d::Unit(a).cross(lever);
    }
  }
}

BodyPose TransformPose(const Eigen::Isometry3d& camera_from_scene, const BodyPose& pose) {
  BodyPose out = pose;
  out.root_position = camera_from_scene * pose.root_position;
  out.rotation[0] = Eigen::Quaterniond(camera_from_scene.rotation()) * pose.rotation[0];
  return out;
}

BodyPose InterpolatePoses(const BodyPose& a, const BodyPose& b, double t) {
  std::array<double, kNumParts> t_per_part;
  t_per_part.fill(t);
  return InterpolatePoses(a, b, t_per_part);
}

BodyPose InterpolatePoses(const BodyPose& a,
                          const BodyPose& b,
                          const std::array<double, kNumParts>& t_per_part) {
  BodyPose out;
  const double t_root = t_per_part[0];
  out.root_position = (1 - t_root) * a.root_position + t_root * b.root_position;
  for (int i = 0; i < kNumParts; ++i)
    out.rotation[i] = a.rotation[i].slerp(t_per_part[i], b.rotation[i]);
  return out;
}

}  // namespace vmocap
