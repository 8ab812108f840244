// Part shapes (part_shape.h).
#include "vmocap/render/part_shape.h"

#include <cmath>

namespace vmocap {
namespace {

// Torso caps are flattened so that the chest's top does not swallow the neck and the waist's bottom
// does not bulge below the hips; limb caps are round.
constexpr double kTorsoCapFlattening = 0.35;

}  // namespace

PartShape PartShapeOf(const BodyModel& model, Part part) {
  const BodyDimensions& d = model.dimensions();
  const Eigen::Vector3d& end = model.end_in_part(part);
  const double length = end.norm();
  const Eigen::Vector3d along = end / length;
  // Every segment lies in the part's y-z plane, so the part's x axis is already across it.
  const Eigen::Vector3d across_x = (Eigen::Vector3d::UnitX() - along.x() * along).normalized();
  const Eigen::Vector3d across_z = along.cross(across_x);
  PartShape s;
  s.part_from_local.col(0) = across_x;
  s.part_from_local.col(1) = across_z;
  s.part_from_local.col(2) = along;
  const Eigen::Vector2d& r0 = d.radius_start[Index(part)];
  const Eigen::Vector2d& r1 = d.radius_end[Index(part)];
  const double sx = 0.5 * (r0.x() + r1.x()), sz = 0.5 * (r0.y() + r1.y());
  if (part == Part::kHead) {  // one ellipsoid from the neck end to the crown
    s.scale = {sx, sz, 0.5 * length};
    s.za = s.zb = 1.0;
    s.ra = s.rb = 1.0;
    return s;
  }
  const bool torso = part == Part::kWaist || part == Part::kChest;
  const double sw = std::sqrt(sx * sz) * (torso ? kTorsoCapFlattening : 1.0);
  s.scale = {sx, sz, sw};
  s.za = 0;
  s.zb = length / sw;
  s.ra = std::sqrt(r0.x() / sx * r0.y() / sz);
  s.rb = std::sqrt(r1.x() / sx * r1.y() / sz);
  return s;
}

}  // namespace vmocap
