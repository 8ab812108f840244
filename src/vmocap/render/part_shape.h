// The shape of each body part, shared by the rasteriser and the glTF mannequin mesh: a tapered
// elliptic capsule along the part's segment (joint -> end_in_part), the head one ellipsoid.
#pragma once

#include <Eigen/Core>

#include "vmocap/body/body_model.h"

namespace vmocap {

// A part's shape in its own frame. In "scaled" coordinates q = diag(1/scale) * local_from_part * p
// the shape is a round cone along the q_z axis: the convex hull of the sphere of radius ra at (0,
// 0, za) and the sphere of radius rb at (0, 0, zb). Mapped back, the spheres become the end
// ellipsoids and the cross sections ellipses whose half-widths vary linearly along the segment
// (BodyDimensions::radius_start and radius_end). For the head za == zb, ra == rb: one ellipsoid.
struct PartShape {
  Eigen::Matrix3d part_from_local;  // columns: across (x), across (z-like), along the segment
  Eigen::Vector3d scale;            // metres per scaled unit along the local axes
  double za = 0, zb = 0, ra = 1, rb = 1;
};

// Returns the shape of `part` of `model`.
PartShape PartShapeOf(const BodyModel& model, Part part);

}  // namespace vmocap
