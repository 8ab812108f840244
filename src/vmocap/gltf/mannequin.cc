// The mannequin mesh: each part shape as rings of vertices from one end cap to the other.
#include <cmath>
#include <numbers>

#include "vmocap/core/error.h"
#include "vmocap/gltf/mannequin_internal.h"
#include "vmocap/render/part_shape.h"

namespace vmocap {
namespace {

constexpr int kSegments = 24;     // vertices around each ring
constexpr int kCapRings = 9;      // rings on each end cap, pole to the tangent circle included
constexpr int kSphereRings = 17;  // rings of a one-ellipsoid part (the head), pole to pole

Eigen::Vector3f ColourOf(Part part) {
  const std::string& name = PartName(part);
  if (name.starts_with("l_")) return {0.20f, 0.45f, 0.85f};  // left: blue
  if (name.starts_with("r_")) return {0.85f, 0.40f, 0.20f};  // right: orange
  return {0.75f, 0.75f, 0.72f};
}

// One ring of the shape: its centre height and radius in scaled coordinates and the elevation of
// its normal (radians, -pi/2 at the start pole, +pi/2 at the end pole).
struct Ring {
  double z, radius, elevation;
};

std::vector<Ring> RingsOf(const PartShape& s) {
  std::vector<Ring> rings;
  const double length = s.zb - s.za;
  auto cap = [&](double centre, double r, double from, double to, int n) {
    for (int i = 0; i < n; ++i) {
      const double e = from + (to - from) * i / (n - 1);
      rings.push_back({centre + r * std::sin(e), r * std::cos(e), e});
    }
  };
  const double half_pi = std::numbers::pi / 2;
  if (length <= std::abs(s.ra - s.rb) + 1e-12) {  // one sphere holds the other: the larger alone
    const bool a = s.ra >= s.rb;
    cap(a ? s.za : s.zb, a ? s.ra : s.rb, -half_pi, half_pi, kSphereRings);
    return rings;
  }
  // The side is the cone tangent to both spheres, its normals at elevation asin((ra - rb) / L):
  // cap A up to there, then cap B from there (the strip between the two is the side).
  const double tangent = std::asin((s.ra - s.rb) / length);
  cap(s.za, s.ra, -half_pi, tangent, kCapRings);
  cap(s.zb, s.rb, tangent, half_pi, kCapRings);
  return rings;
}

}  // namespace

MannequinMesh MakeMannequinMesh(const BodyModel& model, const std::vector<RigJoint>& rig) {
  const std::vector<Eigen::Vector3d> rest = RigRestPositions(rig);
  MannequinMesh mesh;
  for (int p = 0; p < kNumParts; ++p) {
    const Part part = PartAt(p);
    int joint = -1;  // the rig joint at the part's own joint
    for (size_t j = 0; j < rig.size() && joint < 0; ++j) {
      if (rig[j].part == part && !rig[j].end_site && rig[j].point_in_part.isZero())
        joint = static_cast<int>(j);
    }
    VMOCAP_CHECK(joint >= 0) << "no rig joint for " << PartName(part);
    const PartShape shape = PartShapeOf(model, part);
    // rig (T-pose) from scaled shape coordinates, for points and for normals.
    const Eigen::Matrix3d rig_from_local =
        RigFromBody() * TPoseFromRest(part) * shape.part_from_local;
    const Eigen::Matrix3d point_map = rig_from_local * shape.scale.asDiagonal();
    const Eigen::Matrix3d normal_map = rig_from_local * shape.scale.cwiseInverse().asDiagonal();
    const std::vector<Ring> rings = RingsOf(shape);
    const auto first = static_cast<std::uint32_t>(mesh.positions.size());
    for (const Ring& ring : rings) {
      for (int k = 0; k < kSegments; ++k) {
        const double theta = 2 * std::numbers::pi * k / kSegments;
        const Eigen::Vector3d q(
            ring.radius * std::cos(theta), ring.radius * std::sin(theta), ring.z);
        const Eigen::Vector3d n(std::cos(ring.elevation) * std::cos(theta),
                                std::cos(ring.elevation) * std::sin(theta),
                                std::sin(ring.elevation));
        mesh.positions.push_back((rest[joint] + point_map * q).cast<float>());
        mesh.normals.push_back((normal_map * n).normalized().cast<float>());
        mesh.colours.push_back(ColourOf(part));
        mesh.joints.push_back(static_cast<std::uint16_t>(joint));
      }
    }
    for (size_t r = 0; r + 1 < rings.size(); ++r) {
      for (int k = 0; k < kSegments; ++k) {
        const std::uint32_t a = first + static_cast<std::uint32_t>(r * kSegments + k);
        const std::uint32_t b =
            first + static_cast<std::uint32_t>(r * kSegments + (k + 1) % kSegments);
        // The first and the last ring are poles (radius 0): one triangle per segment there.
        if (r > 0) mesh.indices.insert(mesh.indices.end(), {a, b, b + kSegments});
        if (r + 2 < rings.size())
          mesh.indices.insert(mesh.indices.end(), {a, b + kSegments, a + kSegments});
      }
    }
  }
  return mesh;
}

}  // namespace vmocap
