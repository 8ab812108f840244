#include "vmocap/render/rasterizer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vmocap/core/error.h"
#include "vmocap/render/part_shape.h"

namespace vmocap {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Ray caster of one posed part. Rays leave the camera centre along d = (xn, yn, 1), so the ray
// parameter of a hit is its camera z; the affine map to scaled coordinates keeps the parameter.
struct PartCaster {
  Eigen::Matrix3d scaled_from_camera;  // applied to ray directions
  Eigen::Matrix3d
      normal_from_scaled;             // camera normal (unnormalised) from the scaled-space gradient
  Eigen::Vector3d origin_a;           // camera centre in scaled coordinates, relative to sphere A
  double ra = 1, rb = 1, length = 0;  // scaled sphere radii and centre distance
  bool single_sphere = false;         // one sphere contains the other: only the larger one counts
  double c_a = 0, c_b = 0;            // |o - centre|^2 - r^2 of the two spheres
  double sin_a = 0, cos2_a = 1, cos_a = 1, g0 = 0, c_side = 0, h_low = 0, h_high = 0;

  PartCaster() = default;
  PartCaster(const PartShape& shape,
             const Eigen::Matrix3d& camera_from_part,
             const Eigen::Vector3d& joint) {
    const Eigen::Matrix3d camera_from_local = camera_from_part * shape.part_from_local;
    const Eigen::Vector3d inv_scale = shape.scale.cwiseInverse();
    scaled_from_camera = inv_scale.asDiagonal() * camera_from_local.transpose();
    normal_from_scaled = camera_from_local * inv_scale.asDiagonal();
    origin_a = -(scaled_from_camera * joint) - Eigen::Vector3d(0, 0, shape.za);
    ra = shape.ra;
    rb = shape.rb;
    length = shape.zb - shape.za;
    single_sphere = length <= std::abs(ra - rb) + 1e-12;
    if (single_sphere && rb > ra) {  // keep the larger sphere as "A"
      origin_a.z() -= length;
      std::swap(ra, rb);
      length = 0;
    }
    const Eigen::Vector3d origin_b = origin_a - Eigen::Vector3d(0, 0, length);
    c_a = origin_a.squaredNorm() - ra * ra;
    c_b = origin_b.squaredNorm() - rb * rb;
    if (!single_sphere) {
      // Side: the cone tangent to both spheres, generators at angle asin((ra - rb) / length) to the
      // axis. On it, cos(a) * radial = ra - sin(a) * axial, for axial between the two tangent
      // circles.
      sin_a = (ra - rb) / length;
      cos2_a = 1 - sin_a * sin_a;
      cos_a = std::sqrt(cos2_a);
      g0 = ra - sin_a * origin_a.z();
      c_side = cos2_a * (origin_a.x() * origin_a.x() + origin_a.y() * origin_a.y()) - g0 * g0;
      h_low = sin_a * ra;
      h_high = sin_a * ra + length * cos2_a;
    }
  }

  // Returns the ray parameter (camera z) of the first hit along scaled direction `dq`, +inf for a
  // miss; `kind` says which surface was hit (0: sphere A, 1: sphere B, 2: side).
  double Hit(const Eigen::Vector3d& dq, int* kind) const {
    const double dd = dq.squaredNorm();
    double best = kInf;
    const double b_a = origin_a.dot(dq);
    const double disc_a = b_a * b_a - dd * c_a;
    if (disc_a >= 0) {
      const double t = (-b_a - std::sqrt(disc_a)) / dd;
      if (t > 0) {
        best = t;
        *kind = 0;
      }
    }
    if (single_sphere) return best;
    const double b_b = b_a - length * dq.z();
    const double disc_b = b_b * b_b - dd * c_b;
    if (disc_b >= 0) {
      const double t = (-b_b - std::sqrt(disc_b)) / dd;
      if (t > 0 && t < best) {
        best = t;
        *kind = 1;
      }
    }
    // cos^2(a) |P_radial|^2 - (ra - sin(a) P_axial)^2 = 0 with P = o + t dq: a quadratic in t.
    const double r2 = dq.x() * dq.x() + dq.y() * dq.y();
    const double r1 = origin_a.x() * dq.x() + origin_a.y() * dq.y();
    const double qa = cos2_a * r2 - sin_a * sin_a * dq.z() * dq.z();
    const double qb = cos2_a * r1 + sin_a * dq.z() * g0;
    const double disc = qb * qb - qa * c_side;
    if (disc < 0) return best;
    const double root = std::sqrt(disc);
    auto consider = [&](double t) {
      if (t <= 0 || t >= best) return;
      const double h = origin_a.z() + t * dq.z();
      if (h < h_low || h > h_high) return;
      best = t;
      *kind = 2;
    };
    if (std::abs(qa) > 1e-14 * dd) {
      consider((-qb - root) / qa);
      consider((-qb + root) / qa);
    } else if (qb != 0) {
      consider(-c_side / (2 * qb));
    }
    return best;
  }

  // Returns the outward unit normal in the camera frame at the hit `t` of kind `kind` along `dq`.
  Eigen::Vector3d Normal(const Eigen::Vector3d& dq, double t, int kind) const {
    const Eigen::Vector3d p = origin_a + t * dq;
    Eigen::Vector3d n;
    if (kind == 0) {
      n = p;
    } else if (kind == 1) {
      n = p - Eigen::Vector3d(0, 0, length);
    } else {
      const double radial = std::hypot(p.x(), p.y());
      n = {cos_a * p.x() / radial, cos_a * p.y() / radial, sin_a};
    }
    return (normal_from_scaled * n).normalized();
  }
};

// Camera-frame ellipsoid {centre + axes * u : |u| <= 1}.
struct Ellipsoid {
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes;
};

// Pixel range [lo, hi] of the ellipsoid's image along pixel axis `axis` (0 = x, 1 = y), from the
// tangent planes through the camera centre (dual quadric). Returns false when the ellipsoid is not
// entirely in front of the camera.
bool ProjectedRange(
    const Ellipsoid& e, const PinholeCamera& camera, int axis, double* lo, double* hi) {
  const Eigen::Matrix3d m = e.axes * e.axes.transpose() - e.centre * e.centre.transpose();
  if (e.centre.z() <= 0 || m(2, 2) >= 0) return false;
  // Plane x_n = a (normalised image coordinate) is tangent when m_aa - 2 a m_a2 + a^2 m_22 = 0.
  const double disc = m(axis, 2) * m(axis, 2) - m(axis, axis) * m(2, 2);
  const double root = std::sqrt(std::max(disc, 0.0));
  const double a0 = (m(axis, 2) + root) / m(2, 2), a1 = (m(axis, 2) - root) / m(2, 2);
  const double f = axis == 0 ? camera.fx : camera.fy, c = axis == 0 ? camera.cx : camera.cy;
  *lo = f * std::min(a0, a1) + c;
  *hi = f * std::max(a0, a1) + c;
  return true;
}

// The posed part's two end ellipsoids (their hull is the part).
std::array<Ellipsoid, 2> EndEllipsoids(const PartShape& shape,
                                       const Eigen::Matrix3d& camera_from_part,
                                       const Eigen::Vector3d& joint) {
  const Eigen::Matrix3d camera_from_local = camera_from_part * shape.part_from_local;
  const Eigen::Matrix3d unit_axes = camera_from_local * shape.scale.asDiagonal();
  std::array<Ellipsoid, 2> out;
  out[0] = {joint + unit_axes.col(2) * shape.za, unit_axes * shape.ra};
  out[1] = {joint + unit_axes.col(2) * shape.zb, unit_axes * shape.rb};
  return out;
}

void ClearRegion(PartRaster* raster, const cv::Rect& region) {
  if (region.empty()) return;
  raster->part(region).setTo(-1);
  raster->depth(region).setTo(std::numeric_limits<float>::infinity());
  raster->surface(region).setTo(cv::Scalar::all(0));
  raster->normal(region).setTo(cv::Scalar::all(0));
}

}  // namespace

void Rasterizer::Render(const BodyModel& model,
                        const BodyKinematics& kinematics,
                        const PinholeCamera& camera,
                        PartRaster* raster,
                        std::uint32_t part_mask) {
  VMOCAP_CHECK(camera.IsValid()) << "camera " << camera.width << "x" << camera.height;
  const int width = camera.width, height = camera.height;
  const cv::Rect image(0, 0, width, height);
  PartRaster& r = *raster;
  const bool sized = r.part.rows == height && r.part.cols == width && r.part.type() == CV_8S &&
                     r.depth.size() == r.part.size() && r.depth.type() == CV_32F &&
                     r.surface.size() == r.part.size() && r.surface.type() == CV_32FC3 &&
                     r.normal.size() == r.part.size() && r.normal.type() == CV_32FC3;
  if (sized) {
    ClearRegion(&r, r.bounds & image);
  } else {
    r.part.create(height, width, CV_8S);
    r.depth.create(height, width, CV_32F);
    r.surface.create(height, width, CV_32FC3);
    r.normal.create(height, width, CV_32FC3);
    ClearRegion(&r, image);
  }
  int min_x = width, min_y = height, max_x = -1, max_y = -1;
  const double inv_fx = 1.0 / camera.fx, inv_fy = 1.0 / camera.fy;

  for (int i = 0; i < kNumParts; ++i) {
    if (!(part_mask & (1u << i))) continue;
    const Part part = PartAt(i);
    const PartShape shape = PartShapeOf(model, part);
    const Eigen::Matrix3d& camera_from_part = kinematics.camera_from_part[i];
    const Eigen::Vector3d& joint = kinematics.joint_position[i];

    // Pixel box: the union of the end ellipsoids' images bounds the hull's image.
    int x0 = 0, x1 = width - 1, y0 = 0, y1 = height - 1;
    double near_z = 0;  // no visible point of the part is nearer than this
    {
      const auto ends = EndEllipsoids(shape, camera_from_part, joint);
      double lo_x = kInf, hi_x = -kInf, lo_y = kInf, hi_y = -kInf;
      bool in_front = true, behind = true;
      near_z = kInf;
      for (const Ellipsoid& e : ends) {
        const double z_extent = e.axes.row(2).norm();
        near_z = std::min(near_z, e.centre.z() - z_extent);
        behind = behind && e.centre.z() + z_extent <= 0;
        double lo, hi;
        if (!ProjectedRange(e, camera, 0, &lo, &hi)) {
          in_front = false;
          continue;
        }
        lo_x = std::min(lo_x, lo);
        hi_x = std::max(hi_x, hi);
        ProjectedRange(e, camera, 1, &lo, &hi);
        lo_y = std::min(lo_y, lo);
        hi_y = std::max(hi_y, hi);
      }
      if (behind) continue;
      if (in_front) {
        x0 = std::max(x0, static_cast<int>(std::ceil(lo_x)));
        x1 = std::min(x1, static_cast<int>(std::floor(hi_x)));
        y0 = std::max(y0, static_cast<int>(std::ceil(lo_y)));
        y1 = std::min(y1, static_cast<int>(std::floor(hi_y)));
      }
      near_z = std::max(near_z, 0.0);
    }
    if (x0 > x1 || y0 > y1) continue;

    const PartCaster caster(shape, camera_from_part, joint);
    const Eigen::Matrix3d& m = caster.scaled_from_camera;
    const Eigen::Vector3d step_x = m.col(0) * inv_fx, step_y = m.col(1) * inv_fy;
    const Eigen::Vector3d base = m.col(2) - camera.cx * step_x - camera.cy * step_y;
    const auto part_id = static_cast<std::int8_t>(i);
    for (int y = y0; y <= y1; ++y) {
      float* depth_row = r.depth.ptr<float>(y);
      std::int8_t* part_row = r.part.ptr<std::int8_t>(y);
      cv::Vec3f* surface_row = r.surface.ptr<cv::Vec3f>(y);
      cv::Vec3f* normal_row = r.normal.ptr<cv::Vec3f>(y);
      const Eigen::Vector3d row_base = base + y * step_y;
      for (int x = x0; x <= x1; ++x) {
        if (depth_row[x] <= near_z) continue;  // already covered by something nearer than this part
        const Eigen::Vector3d dq = row_base + x * step_x;
        int kind = 0;
        const double t = caster.Hit(dq, &kind);
        if (!(t < depth_row[x])) continue;
        depth_row[x] = static_cast<float>(t);
        part_row[x] = part_id;
        surface_row[x] = cv::Vec3f(static_cast<float>(t * (x - camera.cx) * inv_fx),
                                   static_cast<float>(t * (y - camera.cy) * inv_fy),
                                   static_cast<float>(t));
        const Eigen::Vector3d n = caster.Normal(dq, t, kind);
        normal_row[x] = cv::Vec3f(
            static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()));
        min_x = std::min(min_x, x);
        max_x = std::max(max_x, x);
        min_y = std::min(min_y, y);
        max_y = std::max(max_y, y);
      }
    }
  }
  r.bounds = max_x < 0 ? cv::Rect() : cv::Rect(min_x, min_y, max_x - min_x + 1, max_y - min_y + 1);
}

double Rasterizer::PartEntryDepth(const BodyModel& model,
                                  const BodyKinematics& kinematics,
                                  const PinholeCamera& camera,
                                  Part part,
                                  const Eigen::Vector2d& pixel) {
  const PartCaster caster(PartShapeOf(model, part),
                          kinematics.camera_from_part[Index(part)],
                          kinematics.joint_position[Index(part)]);
  const Eigen::Vector3d d(
      (pixel.x() - camera.cx) / camera.fx, (pixel.y() - camera.cy) / camera.fy, 1.0);
  int kind = 0;
  return caster.Hit(caster.scaled_from_camera * d, &kind);
}

std::array<bool, kNumLandmarks> LandmarkVisibility(const BodyModel& model,
                                                   const BodyKinematics& kinematics,
                                                   const PinholeCamera& camera,
                                                   const PartRaster& raster,
                                                   double tolerance_m) {
  const Landmarks3d landmarks = LandmarkPositions(model, kinematics);
  std::array<bool, kNumLandmarks> visible;
  for (int l = 0; l < kNumLandmarks; ++l) {
    const Eigen::Vector3d& p = landmarks[l];
    visible[l] = false;
    if (p.z() <= 0) continue;
    const Eigen::Vector2d pixel = camera.Project(p);
    const long px = std::lround(pixel.x()), py = std::lround(pixel.y());
    if (px < 0 || py < 0 || px >= camera.width || py >= camera.height) continue;
    // The landmark's own surface towards the camera: where the ray through its pixel enters its
    // part (or the parent part whose segment ends at it); a landmark on the surface (a tip) is its
    // own surface.
    const Part own = model.anchor(LandmarkAt(l)).part;
    double own_depth =
        std::min(p.z(), Rasterizer::PartEntryDepth(model, kinematics, camera, own, pixel));
    if (const std::optional<Part> parent = ParentOf(own);
        parent && LandmarkAtPartEnd(*parent) == LandmarkAt(l)) {
      own_depth = std::min(own_depth,
                           Rasterizer::PartEntryDepth(model, kinematics, camera, *parent, pixel));
    }
    const double rendered = raster.depth.at<float>(static_cast<int>(py), static_cast<int>(px));
    visible[l] = !(rendered < own_depth - tolerance_m);
  }
  return visible;
}

}  // namespace vmocap
