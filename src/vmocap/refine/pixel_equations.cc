// GradientTracker's per-pixel equations: each model pixel's residual and s-vector (g, P x g), by
// rasterising (CollectPixels) or by moving the collected surface points (UpdatePixels).
#include <cmath>

#include "vmocap/core/error.h"
#include "vmocap/refine/gradient_tracker.h"
#include "vmocap/refine/gradient_tracker_internal.h"

namespace vmocap {

using refine_internal::kMaxChainColumns;
using refine_internal::PartTwists;
using refine_internal::Twists;

void GradientTracker::CollectPixels(const ImagePyramid& target,
                                    int level,
                                    const BodyKinematics& kinematics) {
  const PinholeCamera cam = LevelCamera(camera_, level);
  const double start = ThreadCpuSeconds();
  PartRaster& raster = rasters_[level];
  rasterizer_.Render(model_, kinematics, cam, &raster, part_mask_);
  const double rasterised = ThreadCpuSeconds();
  times_.rasterise_s += (rasterised - start);

  // Per part: reference_from_current rigid transform of the part's points, and part_from_camera.
  std::array<Eigen::Matrix3f, kNumParts> ref_rotation, cur_rotation_t;
  std::array<Eigen::Vector3f, kNumParts> ref_translation, cur_origin;
  for (int i = 0; i < kNumParts; ++i) {
    cur_rotation_t[i] = kinematics.camera_from_part[i].transpose().cast<float>();
    cur_origin[i] = kinematics.joint_position[i].cast<float>();
    const Eigen::Matrix3d r =
        reference_kinematics_.camera_from_part[i] * kinematics.camera_from_part[i].transpose();
    ref_rotation[i] = r.cast<float>();
    ref_translation[i] =
        (reference_kinematics_.joint_position[i] - r * kinematics.joint_position[i]).cast<float>();
  }
  const cv::Mat& image = target.image(level);
  const cv::Mat& grad_x = target.gradient_x(level);
  const cv::Mat& grad_y = target.gradient_y(level);
  const cv::Mat& ref_image = reference_.image(level);
  const PartRaster& ref_raster = reference_rasters_[level];
  const float fx = static_cast<float>(cam.fx), fy = static_cast<float>(cam.fy);
  const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
  const float max_u = static_cast<float>(ref_image.cols - 1),
              max_v = static_cast<float>(ref_image.rows - 1);
  const float tolerance = static_cast<float>(options_.solve.visibility_tolerance_m);

  pixels_.clear();
  const cv::Rect& b = raster.bounds;
  for (int y = b.y; y < b.y + b.height; ++y) {
    const std::int8_t* part_row = raster.part.ptr<std::int8_t>(y);
    const cv::Vec3f* surface_row = raster.surface.ptr<cv::Vec3f>(y);
    const float* e_row = image.ptr<float>(y);
    const float* gx_row = grad_x.ptr<float>(y);
    const float* gy_row = grad_y.ptr<float>(y);
    for (int x = b.x; x < b.x + b.width; ++x) {
      const int part = part_row[x];
      if (part < 0) continue;
      const Eigen::Vector3f p(surface_row[x][0], surface_row[x][1], surface_row[x][2]);
      const Eigen::Vector3f q = ref_rotation[part] * p + ref_translation[part];
      if (q.z() <= 0) continue;
      const float u = fx * q.x() / q.z() + cx, v = fy * q.y() / q.z() + cy;
      if (!(u >= 0 && v >= 0 && u <= max_u && v <= max_v)) continue;
      // Visible in the reference: nothing in front of it there (parts overlap at joints, so the
      // depth decides, not the part id).
      const int iu = static_cast<int>(u + 0.5f), iv = static_cast<int>(v + 0.5f);
      if (ref_raster.depth.at<float>(iv, iu) < q.z() - tolerance) continue;
      Pixel& px = pixels_.emplace_back();
      px.x = static_cast<std::int16_t>(x);
      px.y = static_cast<std::int16_t>(y);
      px.part = part;
      px.appearance = SampleBilinear(ref_image, u, v);
      px.residual = e_row[x] - px.appearance;
      const Eigen::Vector3f local = cur_rotation_t[part] * (p - cur_origin[part]);
      px.local[0] = local.x(), px.local[1] = local.y(), px.local[2] = local.z();
      // g = J_projection^T grad(E); s = (g, p x g).
      const float inv_z = 1.0f / p.z();
      const float gu = gx_row[x] * fx * inv_z, gv = gy_row[x] * fy * inv_z;
      const Eigen::Vector3f g(gu, gv, -(gu * p.x() + gv * p.y()) * inv_z);
      const Eigen::Vector3f m = p.cross(g);
      px.s[0] = g.x(), px.s[1] = g.y(), px.s[2] = g.z();
      px.s[3] = m.x(), px.s[4] = m.y(), px.s[5] = m.z();
    }
  }
  times_.accumulate_s += (ThreadCpuSeconds() - rasterised);
}

void GradientTracker::UpdatePixels(const ImagePyramid& target,
                                   int level,
                                   const BodyKinematics& kinematics) {
  const double start = ThreadCpuSeconds();
  const PinholeCamera cam = LevelCamera(camera_, level);
  std::array<Eigen::Matrix3f, kNumParts> rotation;
  std::array<Eigen::Vector3f, kNumParts> origin;
  for (int i = 0; i < kNumParts; ++i) {
    rotation[i] = kinematics.camera_from_part[i].cast<float>();
    origin[i] = kinematics.joint_position[i].cast<float>();
  }
  const cv::Mat& image = target.image(level);
  const cv::Mat& grad_x = target.gradient_x(level);
  const cv::Mat& grad_y = target.gradient_y(level);
  const float fx = static_cast<float>(cam.fx), fy = static_cast<float>(cam.fy);
  const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
  const float max_u = static_cast<float>(image.cols - 1),
              max_v = static_cast<float>(image.rows - 1);
  size_t kept = 0;
  for (size_t i = 0; i < pixels_.size(); ++i) {
    Pixel px = pixels_[i];
    const Eigen::Vector3f p =
        rotation[px.part] * Eigen::Vector3f(px.local[0], px.local[1], px.local[2]) +
        origin[px.part];
    if (p.z() <= 0) continue;
    const float inv_z = 1.0f / p.z();
    const float u = fx * p.x() * inv_z + cx, v = fy * p.y() * inv_z + cy;
    if (!(u >= 0 && v >= 0 && u <= max_u && v <= max_v)) continue;
    px.residual = SampleBilinear(image, u, v) - px.appearance;
    const float gu = SampleBilinear(grad_x, u, v) * fx * inv_z;
    const float gv = SampleBilinear(grad_y, u, v) * fy * inv_z;
    const Eigen::Vector3f g(gu, gv, -(gu * p.x() + gv * p.y()) * inv_z);
    const Eigen::Vector3f m = p.cross(g);
    px.s[0] = g.x(), px.s[1] = g.y(), px.s[2] = g.z();
    px.s[3] = m.x(), px.s[4] = m.y(), px.s[5] = m.z();
    pixels_[kept++] = px;
  }
  pixels_.resize(kept);
  times_.accumulate_s += ThreadCpuSeconds() - start;
}

PixelEquations GradientTracker::Linearize(const ImagePyramid& target,
                                          int level,
                                          const BodyPose& pose) {
  VMOCAP_CHECK(level >= options_.pyramid.finest_level && level < EffectiveLevels(target))
      << "level " << level;
  BodyKinematics kinematics;
  ForwardKinematics(model_, pose, &kinematics);
  CollectPixels(target, level, kinematics);
  const PinholeCamera cam = LevelCamera(camera_, level);
  PixelEquations out;
  const int n = static_cast<int>(pixels_.size());
  out.residual.resize(n);
  out.jacobian = Eigen::MatrixXd::Zero(n, param_.num_parameters());
  std::array<Twists, kNumParts> twists;
  std::array<std::array<int, kMaxChainColumns>, kNumParts> columns;
  for (int i = 0; i < kNumParts; ++i) {
    PartTwists(model_, param_, kinematics, PartAt(i), &twists[i], &columns[i]);
  }
  for (int i = 0; i < n; ++i) {
    const Pixel& px = pixels_[i];
    out.residual[i] = px.residual;
    Eigen::Matrix<double, 6, 1> s;
    for (int k = 0; k < 6; ++k) s[k] = px.s[k];
    const Eigen::RowVectorXd row = s.transpose() * twists[px.part];
    for (int c = 0; c < row.size(); ++c) out.jacobian(i, columns[px.part][c]) = row[c];
  }
  for (const Pixel& px : pixels_) {
    const cv::Vec3f sp = rasters_[level].surface.at<cv::Vec3f>(px.y, px.x);
    const Eigen::Vector3d p(sp[0], sp[1], sp[2]);
    const Part part = PartAt(px.part);
    out.points.push_back(p);
    out.parts.push_back(part);
    out.reference_pixels.push_back(cam.Project(
        reference_kinematics_.ToCamera(part, Rasterizer::PointInPart(kinematics, part, p))));
  }
  VMOCAP_CHECK(static_cast<int>(out.points.size()) == n) << out.points.size() << " vs " << n;
  return out;
}

void GradientTracker::SummarizeParts(StepSummary* summary) const {
  summary->part_residual.fill(0.0);
  summary->part_pixels.fill(0);
  for (const Pixel& px : pixels_) {
    summary->part_residual[px.part] += std::abs(px.residual);
    ++summary->part_pixels[px.part];
  }
  for (int p = 0; p < kNumParts; ++p) {
    if (summary->part_pixels[p] > 0) summary->part_residual[p] /= summary->part_pixels[p];
  }
}

}  // namespace vmocap
