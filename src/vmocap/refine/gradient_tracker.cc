#include "vmocap/refine/gradient_tracker.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <numbers>

#include "vmocap/core/error.h"

namespace vmocap {

namespace {

constexpr int kMaxChainColumns = 18;  // 3 translations + 3 rotations at each of <= 5 chain joints
using Twists = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxChainColumns>;

// The twists (v, w) of every parameter column acting on `part` (its chain's active DOFs), with
// columns.
int PartTwists(const BodyModel& model,
               const PoseParameterization& param,
               const BodyKinematics& kinematics,
               Part part,
               Twists* twists,
               std::array<int, kMaxChainColumns>* columns) {
  twists->resize(6, kMaxChainColumns);
  int n = 0;
  for (int a = 0; a < 3; ++a) {
    if (const int c = param.translation_column(a); c >= 0) {
      twists->col(n).setZero();
      (*twists)(a, n) = 1.0;
      (*columns)[n++] = c;
    }
  }
  for (Part j : model.chain(part)) {
    const Eigen::Vector3d& o = kinematics.joint_position[Index(j)];
    for (int a = 0; a < 3; ++a) {
      if (const int c = param.rotation_column(j, a); c >= 0) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(a);
        twists->col(n) << o.cross(e), e;
        (*columns)[n++] = c;
      }
    }
  }
  twists->conservativeResize(6, n);
  return n;
}

// Approximate image motion (full-resolution pixels) per unit of each parameter: f / z for a
// translation, f * lever / z for a rotation, lever = the part's segment length (at least 0.1 m).
// Scales the prior and the convergence test so both are in pixels.
Eigen::VectorXd PixelsPerUnit(const BodyModel& model,
                              const PoseParameterization& param,
                              const PinholeCamera& camera,
                              const BodyPose& pose) {
  const double f_over_z = 0.5 * (camera.fx + camera.fy) / std::max(pose.root_position.z(), 0.1);
  Eigen::VectorXd scale(param.num_parameters());
  for (int a = 0; a < 3; ++a) {
    if (const int c = param.translation_column(a); c >= 0) scale[c] = f_over_z;
  }
  for (int i = 0; i < kNumParts; ++i) {
    const double lever = std::max(model.end_in_part(PartAt(i)).norm(), 0.1);
    for (int a = 0; a < 3; ++a) {
      if (const int c = param.rotation_column(PartAt(i), a); c >= 0) scale[c] = f_over_z * lever;
    }
  }
  return scale;
}

Eigen::Vector3d LogRotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

double RobustWeight(RobustLoss loss, double r_over_sigma) {
  const double a = std::abs(r_over_sigma);
  switch (loss) {
    case RobustLoss::kHuber: {
      constexpr double k = 1.345;
      return a <= k ? 1.0 : k / a;
    }
    case RobustLoss::kTukey: {
      constexpr double c = 4.685;
      if (a >= c) return 0.0;
      const double t = 1.0 - (a / c) * (a / c);
      return t * t;
    }
  }
  return 1.0;
}

// The residual scale sigma of `pixels` (gray levels): 1.4826 times their median absolute residual
// (sigma for Gaussian noise), at least `floor`. Uses `scratch` for the median; writes the sum of
// the absolute residuals to `sum_abs` when given.
template <typename Pixels>
double ResidualScale(const Pixels& pixels,
                     double floor,
                     std::vector<float>* scratch,
                     double* sum_abs = nullptr) {
  const int n = static_cast<int>(pixels.size());
  scratch->resize(n);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    (*scratch)[i] = std::abs(pixels[i].residual);
    sum += (*scratch)[i];
  }
  if (sum_abs) *sum_abs = sum;
  if (n == 0) return floor;
  std::nth_element(scratch->begin(), scratch->begin() + n / 2, scratch->end());
  return std::max(floor, 1.4826 * (*scratch)[n / 2]);
}

}  // namespace

SubtreeFit SubtreeFitOf(const StepSummary& step) {
  SubtreeFit fit;
  for (int p = 0; p < kNumParts; ++p) {
    fit.residual[p] = step.part_residual[p] * step.part_pixels[p];
    fit.pixels[p] = step.part_pixels[p];
  }
  SumOverSubtrees(&fit.residual);
  SumOverSubtrees(&fit.pixels);
  for (int p = 0; p < kNumParts; ++p) {
    if (fit.pixels[p] > 0) fit.residual[p] /= fit.pixels[p];
  }
  return fit;
}

double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

bool GradientTrackerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (pyramid_levels < 1 || pyramid_levels > kMaxPyramidLevels) {
    return fail("pyramid_levels must be 1.." + std::to_string(kMaxPyramidLevels));
  }
  if (finest_level < 0 || finest_level >= pyramid_levels) {
    return fail("finest_level must be 0..pyramid_levels-1");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (min_part_pixels < 0) return fail("min_part_pixels must be >= 0");
  if (!(convergence_px > 0)) return fail("convergence_px must be > 0");
  if (!(min_robust_scale > 0)) return fail("min_robust_scale must be > 0");
  if (!(prior_weight >= 0)) return fail("prior_weight must be >= 0");
  if (!(smoothing_sigma_px >= 0)) return fail("smoothing_sigma_px must be >= 0");
  if (!(visibility_tolerance_m > 0)) return fail("visibility_tolerance_m must be > 0");
  if (!(agreement_scale_body_fraction > 0))
    return fail("agreement_scale_body_fraction must be > 0");
  if (!(blend_residual_power >= 0)) return fail("blend_residual_power must be >= 0");
  if (!(blend_min_subtree_fraction >= 0 && blend_min_subtree_fraction <= 1))
    return fail("blend_min_subtree_fraction must be 0..1");
  if (!(constant_velocity_weight >= 0 && constant_velocity_weight <= 1)) {
    return fail("constant_velocity_weight must be 0..1");
  }
  if (!(limb_search_deg >= 0 && limb_search_step_deg > 0 && limb_search_min_gain >= 0 &&
        limb_search_min_gain < 1 && limb_search_min_scale >= 0 && limb_search_level_offset >= 0)) {
    return fail(
        "limb_search_deg and limb_search_min_scale must be >= 0, limb_search_step_deg > 0, "
        "limb_search_min_gain 0..1 (exclusive) and limb_search_level_offset >= 0");
  }
  if (anchor_levels < 0 || anchor_levels > pyramid_levels) {
    return fail("anchor_levels must be 0..pyramid_levels");
  }
  return true;
}

Eigen::VectorXd PoseOffset(const PoseParameterization& param,
                           const BodyModel& model,
                           const BodyPose& from,
                           const BodyPose& to) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(param.num_parameters());
  for (int a = 0; a < 3; ++a) {
    if (const int c = param.translation_column(a); c >= 0) {
      x[c] = to.root_position[a] - from.root_position[a];
    }
  }
  // Apply rotates part i by exp(w) in camera axes after its ancestors reached `to`:
  // camera_from_part_to = exp(w) * camera_from_parent_to * from.rotation[i].
  BodyKinematics k_to;
  ForwardKinematics(model, to, &k_to);
  for (int i = 0; i < kNumParts; ++i) {
    const std::optional<Part> parent = ParentOf(PartAt(i));
    const Eigen::Matrix3d parent_to =
        parent ? k_to.camera_from_part[Index(*parent)] : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d w = LogRotation(
        k_to.camera_from_part[i] * (parent_to * from.rotation[i].toRotationMatrix()).transpose());
    for (int a = 0; a < 3; ++a) {
      if (const int c = param.rotation_column(PartAt(i), a); c >= 0) x[c] = w[a];
    }
  }
  return x;
}

GradientTracker::GradientTracker(const BodyModel& model,
                                 const PinholeCamera& camera,
                                 const DofMask& mask,
                                 const GradientTrackerOptions& options)
    : model_(model), camera_(camera), param_(mask), options_(options) {
  std::string why;
  VMOCAP_CHECK(options.Check(&why)) << why;
  VMOCAP_CHECK(camera.IsValid()) << "camera " << camera.width << "x" << camera.height;
  for (int i = 0; i < kNumParts; ++i) {
    const auto& r = mask.rotation[i];
    if (r[0] || r[1] || r[2] || (i == 0 && param_.num_parameters() > 0)) part_mask_ |= 1u << i;
  }
  rasters_.resize(options.pyramid_levels);
  reference_rasters_.resize(options.pyramid_levels);
  anchor_rasters_.resize(options.pyramid_levels);
}

int GradientTracker::EffectiveLevels(const ImagePyramid& target) const {
  return std::min(options_.pyramid_levels, target.num_levels());
}

void GradientTracker::SetReference(const ImagePyramid& pyramid, const BodyPose& pose) {
  reference_ = pyramid;
  reference_pose_ = pose;
  ForwardKinematics(model_, pose, &reference_kinematics_);
  const double start = ThreadCpuSeconds();
  const int levels = std::min(options_.pyramid_levels, pyramid.num_levels());
  for (int l = options_.finest_level; l < levels; ++l) {
    rasterizer_.Render(
        model_, reference_kinematics_, LevelCamera(camera_, l), &reference_rasters_[l], part_mask_);
  }
  times_.rasterise_s += (ThreadCpuSeconds() - start);
}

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
  const float tolerance = static_cast<float>(options_.visibility_tolerance_m);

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
  VMOCAP_CHECK(level >= options_.finest_level && level < EffectiveLevels(target))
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

StepSummary GradientTracker::Track(const ImagePyramid& target,
                                   const BodyPose& prior,
                                   BodyPose* pose) {
  const StepSummary first = TrackOnce(target, prior, pose);
  if (options_.limb_search_deg <= 0 || first.iterations == 0) return first;
  // A limb the solve left in a wrong basin (a forearm swung 20 degrees past the prediction, its
  // pixels on the background) is turned to the angle its pixels fit best, and the step is solved
  // again from there; the second solve is kept when the whole model then fits the anchor (or the
  // reference) better. Deciding on the solved poses, not on the search's own cost: a striped
  // sleeve over a striped shirt fits many angles of the search about equally well.
  const int levels = std::min(EffectiveLevels(target), reference_.num_levels());
  BodyPose restart = *pose;
  if (!SearchLimbAngles(
          target,
          std::min(levels - 1, options_.finest_level + options_.limb_search_level_offset),
          &restart))
    return first;
  const StepSummary second = TrackOnce(target, prior, &restart);
  constexpr int kWhole = Index(Part::kWaist);  // the root: its subtree is the whole model
  if (SubtreeFitOf(second).residual[kWhole] >= SubtreeFitOf(first).residual[kWhole]) return first;
  *pose = restart;
  return second;
}

StepSummary GradientTracker::TrackOnce(const ImagePyramid& target,
                                       const BodyPose& prior,
                                       BodyPose* pose) {
  VMOCAP_CHECK(pose != nullptr);
  VMOCAP_CHECK(!reference_rasters_.empty() && reference_.num_levels() > 0) << "SetReference first";
  StepSummary summary;
  if (param_.num_parameters() == 0) return summary;
  const int levels = std::min(EffectiveLevels(target), reference_.num_levels());
  if (options_.anchor_levels == 0 || anchor_.num_levels() == 0) {
    SolveLevels(target, prior, levels - 1, options_.finest_level, pose, &summary);
    SummarizeParts(&summary);  // the finest level's last iteration
    return summary;
  }
  // Re-align against the anchor's appearance on the finest levels (the template update with drift
  // correction of Matthews, Ishikawa and Baker 2004): the previous frame's appearance follows
  // shading and deformation but lets the steps' errors accumulate; the anchor never drifts. The
  // first alignment stops at the anchor's coarsest level, so the full-resolution level is solved
  // once (measured, bench paper oracle rows walk / shelf: stopping at level 0 0.75 / 7.08 px, at
  // level 1 0.78 / 7.03 px, with 1.5x fewer pixel visits; linear + refine 6.36 / 20.6 -> 5.59 /
  // 19.5 px). The anchor's result is kept when it fits the image about as well (inlier fraction),
  // so an aged anchor appearance (a limb turned or hidden since) is ignored.
  const int anchor_top = std::min(levels, options_.finest_level + options_.anchor_levels) - 1;
  SolveLevels(target, prior, levels - 1, anchor_top, pose, &summary);
  BodyPose anchored = *pose;
  StepSummary anchored_summary;
  SwapReferenceAndAnchor();
  SolveLevels(target, prior, anchor_top, options_.finest_level, &anchored, &anchored_summary);
  SwapReferenceAndAnchor();
  if (anchored_summary.inlier_fraction >=
      options_.anchor_min_inlier_ratio * summary.inlier_fraction) {
    *pose = anchored;
    anchored_summary.iterations += summary.iterations;
    summary = anchored_summary;
    SummarizeParts(&summary);  // the anchored finest level's last iteration
  } else {
    // The parts' fit to the anchor at the kept pose.
    BodyKinematics kinematics;
    ForwardKinematics(model_, *pose, &kinematics);
    SwapReferenceAndAnchor();
    CollectPixels(target, options_.finest_level, kinematics);
    SwapReferenceAndAnchor();
    SummarizeParts(&summary);
  }
  return summary;
}

bool GradientTracker::SearchLimbAngles(const ImagePyramid& target, int level, BodyPose* pose) {
  BodyKinematics kinematics;
  ForwardKinematics(model_, *pose, &kinematics);
  CollectPixels(target, level, kinematics);
  const int n = static_cast<int>(pixels_.size());
  if (n == 0) return false;
  // Tukey's cost, normalised to 0..1 per pixel, at the whole model's residual scale (most of the
  // body fits at the solved pose), but at least limb_search_min_scale: the solve's own scale on
  // synthetic clips is the 2 gray-level floor, and at that scale every pixel of a limb a pixel off
  // is an outlier, so the cost has a one-step-wide dip and the search lands on stripe aliases.
  const double sigma = ResidualScale(
      pixels_, std::max(options_.min_robust_scale, options_.limb_search_min_scale), &scratch_);
  const double inv_c = 1.0 / (4.685 * sigma);
  const PinholeCamera cam = LevelCamera(camera_, level);
  const cv::Mat& image = target.image(level);
  const double max_u = image.cols - 1, max_v = image.rows - 1;
  std::vector<const Pixel*> subtree;
  // Sum of the cost over `subtree` with the model at `k`; a point that leaves the image costs 1.
  const auto cost = [&](const BodyKinematics& k) {
    double sum = 0;
    for (const Pixel* px : subtree) {
      const Eigen::Vector3d p =
          k.ToCamera(PartAt(px->part), Eigen::Vector3d(px->local[0], px->local[1], px->local[2]));
      const Eigen::Vector2d uv = p.z() > 0 ? cam.Project(p) : Eigen::Vector2d(-1, -1);
      if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= max_u && uv.y() <= max_v)) {
        sum += 1;
        continue;
      }
      const double r =
          SampleBilinear(image, static_cast<float>(uv.x()), static_cast<float>(uv.y())) -
          px->appearance;
      const double a = std::min(std::abs(r) * inv_c, 1.0), t = 1.0 - a * a;
      sum += 1.0 - t * t * t;
    }
    return sum;
  };
  const double search_start = ThreadCpuSeconds();
  const int steps = static_cast<int>(options_.limb_search_deg / options_.limb_search_step_deg);
  const double step_rad = options_.limb_search_step_deg * std::numbers::pi / 180.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(param_.num_parameters());
  bool moved = false;
  // Upper part first (its subtree turns rigidly), then the lower part from there. Searching both
  // together on a grid (every second step, then single steps around the best) was measured and
  // dropped: bench paper walk / shelf, builtin:wave, CMU 131_01 walk, jumping jacks 0.70 / 2.36 /
  // 0.35 / 16.65 / 6.49 px against 0.68 / 2.34 / 0.35 / 15.14 / 5.65; so was searching from the
  // prediction instead of the solved pose (0.74 / 2.41 / 0.34 / 17.00 / 5.14).
  for (Part upper : {Part::kLUpperArm, Part::kRUpperArm, Part::kLThigh, Part::kRThigh}) {
    for (const Part joint : {upper, PartAt(Index(upper) + 1)}) {
      const int column = param_.rotation_column(joint, 2);  // about the optical axis
      if (column < 0) continue;
      std::array<bool, kNumParts> below{};  // the parts `joint` turns
      for (int p = 0; p < kNumParts; ++p) {
        const std::vector<Part>& chain = model_.chain(PartAt(p));
        below[p] = std::find(chain.begin(), chain.end(), joint) != chain.end();
      }
      subtree.clear();
      for (const Pixel& px : pixels_) {
        if (below[px.part]) subtree.push_back(&px);
      }
      if (static_cast<int>(subtree.size()) < options_.min_part_pixels) continue;
      ForwardKinematics(model_, *pose, &kinematics);
      const double start = cost(kinematics);
      double best = start;
      BodyPose best_pose = *pose;
      for (int s = -steps; s <= steps; ++s) {
        if (s == 0) continue;
        x[column] = s * step_rad;
        const BodyPose candidate = param_.Apply(*pose, x);
        ForwardKinematics(model_, candidate, &kinematics);
        if (const double value = cost(kinematics); value < best) {
          best = value;
          best_pose = candidate;
        }
      }
      x[column] = 0;
      if (best < (1.0 - options_.limb_search_min_gain) * start) {
        *pose = best_pose;
        moved = true;
      }
    }
  }
  times_.limb_search_s += ThreadCpuSeconds() - search_start;
  return moved;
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

void GradientTracker::SwapReferenceAndAnchor() {
  std::swap(reference_, anchor_);
  std::swap(reference_pose_, anchor_pose_);
  std::swap(reference_kinematics_, anchor_kinematics_);
  std::swap(reference_rasters_, anchor_rasters_);
}

void GradientTracker::SetAnchor(const ImagePyramid& pyramid, const BodyPose& pose) {
  SwapReferenceAndAnchor();
  SetReference(pyramid, pose);
  SwapReferenceAndAnchor();
}

void GradientTracker::SolveLevels(const ImagePyramid& target,
                                  const BodyPose& prior,
                                  int top_level,
                                  int bottom_level,
                                  BodyPose* pose,
                                  StepSummary* out) {
  StepSummary& summary = *out;
  const int n_params = param_.num_parameters();
  const Eigen::VectorXd pixels_per_unit = PixelsPerUnit(model_, param_, camera_, prior);
  const Eigen::VectorXd prior_diagonal = options_.prior_weight * pixels_per_unit.array().square();

  BodyKinematics kinematics;
  Eigen::MatrixXd H(n_params, n_params);
  Eigen::VectorXd gradient(n_params);
  std::array<Eigen::Matrix<double, 6, 6>, kNumParts> S;
  std::array<Eigen::Matrix<double, 6, 1>, kNumParts> bs;
  std::array<int, kNumParts> counts;
  Twists twists;
  std::array<int, kMaxChainColumns> columns;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(n_params);

  for (int level = top_level; level >= bottom_level; --level) {
    const double level_scale = std::ldexp(1.0, -level);  // level pixels per full-resolution pixel
    bool level_converged = false;
    for (int iteration = 0; iteration < options_.max_iterations; ++iteration) {
      ForwardKinematics(model_, *pose, &kinematics);
      if (iteration == 0 || options_.rasterise_every_iteration) {
        CollectPixels(target, level, kinematics);
      } else {
        UpdatePixels(target, level, kinematics);
      }
      const double start = ThreadCpuSeconds();
      const int n = static_cast<int>(pixels_.size());
      double sum_abs = 0;
      const double sigma = ResidualScale(pixels_, options_.min_robust_scale, &scratch_, &sum_abs);
      for (int p = 0; p < kNumParts; ++p) {
        S[p].setZero();
        bs[p].setZero();
        counts[p] = 0;
      }
      int inliers = 0;
      const double inv_sigma = 1.0 / sigma;
      for (const Pixel& px : pixels_) {
        const double w = RobustWeight(options_.loss, px.residual * inv_sigma);
        if (w >= 0.5) ++inliers;
        if (w <= 0) continue;
        const Eigen::Map<const Eigen::Matrix<float, 6, 1>> s(px.s);
        const Eigen::Matrix<double, 6, 1> sd = s.cast<double>();
        S[px.part].selfadjointView<Eigen::Lower>().rankUpdate(sd, w);
        bs[px.part] += (w * px.residual) * sd;
        ++counts[px.part];
      }
      const double accumulated = ThreadCpuSeconds();
      times_.accumulate_s += (accumulated - start);

      // Normal equations: the data term sums over pixels (gray levels squared); the prior is
      // prior_weight per squared full-resolution pixel of departure, scaled with the pixel count of
      // the level (4x fewer pixels per level) so its balance with the data is the same on every
      // level.
      H.setZero();
      gradient.setZero();
      for (int p = 0; p < kNumParts; ++p) {
        if (counts[p] == 0) continue;
        const int k = PartTwists(model_, param_, kinematics, PartAt(p), &twists, &columns);
        const Eigen::Matrix<double, 6, 6> Sp = S[p].selfadjointView<Eigen::Lower>();
        const Eigen::
            Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxChainColumns, kMaxChainColumns>
                Hp = twists.transpose() * Sp * twists;
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxChainColumns, 1> gp =
            twists.transpose() * bs[p];
        for (int r = 0; r < k; ++r) {
          gradient[columns[r]] += gp[r];
          for (int c = 0; c < k; ++c) H(columns[r], columns[c]) += Hp(r, c);
        }
      }
      // A part's rotation is seen by the pixels of its subtree. Where they are too few on this
      // level (small parts on coarse levels), hold the rotation (heavy damping: it keeps its
      // current value and is solved on a finer level), so a few blurred pixels cannot throw it off.
      std::array<int, kNumParts> subtree_pixels = counts;
      SumOverSubtrees(&subtree_pixels);
      const Eigen::VectorXd offset = PoseOffset(param_, model_, prior, *pose);
      const Eigen::VectorXd level_prior = prior_diagonal * (level_scale * level_scale);
      H.diagonal() += level_prior;
      gradient += level_prior.cwiseProduct(offset);
      for (int i = 0; i < kNumParts; ++i) {
        if (subtree_pixels[i] >= options_.min_part_pixels) continue;
        for (int a = 0; a < 3; ++a) {
          if (const int c = param_.rotation_column(PartAt(i), a); c >= 0)
            H(c, c) += 1e6 * (1.0 + H(c, c));
        }
      }
      ldlt.compute(H);
      const Eigen::VectorXd x = -ldlt.solve(gradient);
      times_.solve_s += (ThreadCpuSeconds() - accumulated);
      if (!x.allFinite()) break;
      *pose = param_.Apply(*pose, x);

      ++summary.iterations;
      summary.num_pixels = n;
      summary.residual = n > 0 ? sum_abs / n : 0.0;
      summary.inlier_fraction = n > 0 ? static_cast<double>(inliers) / n : 0.0;
      const double max_motion_px =
          (x.array().abs() * pixels_per_unit.array()).maxCoeff() * level_scale;
      if (max_motion_px < options_.convergence_px) {
        level_converged = true;
        break;
      }
    }
    if (level == bottom_level) summary.converged = level_converged;
  }
}

}  // namespace vmocap
