// One matching pass: a point followed frame by frame in one direction from a keyframe.
#include <algorithm>
#include <cmath>

#include "vmocap/core/angles.h"
#include "vmocap/track/template_tracker_internal.h"

namespace vmocap::track_internal {

PointPass::Observation PointPass::Step(const cv::Mat& gray, const Eigen::Vector2d& body_shift) {
  // velocity_ is the point's own motion while tracked and its motion relative to the body
  // (decaying) while lost.
  const Eigen::Vector2d predicted =
      point_ + velocity_ + (lost_ ? body_shift : Eigen::Vector2d::Zero());
  const double predicted_angle = angle_ + angular_velocity_;
  int radius = static_cast<int>(std::ceil(options_.search.radius_fraction * length_ +
                                          options_.search.velocity_allowance * velocity_.norm()));
  radius = std::max(radius, options_.search.min_radius_px);
  if (lost_) {
    // Re-detection: the point has moved relative to the body since it was lost by an unknown
    // amount that grows with the time lost, and may have turned any way.
    radius = std::max(
        2 * radius,
        static_cast<int>(std::ceil(std::min(options_.search.lost_max_fraction,
                                            options_.search.lost_growth_fraction * frames_lost_) *
                                   length_)));
  }
  Located found = Locate(gray,
                         current_,
                         predicted,
                         predicted_angle,
                         radius,
                         options_.search.angle_steps * (lost_ ? 2 : 1),
                         lost_ ? 0.0 : motion_prior_);
  const double threshold = lost_ ? options_.residual.recover_ratio : options_.residual.lost_ratio;
  const bool ok = found.inside && found.residual_ratio <= threshold;
  if (ok) Refresh(gray, &found);
  Observation out;
  if (ok) {
    velocity_ = lost_ ? body_shift : Eigen::Vector2d(found.point - point_);
    angular_velocity_ = lost_ ? 0.0 : WrapAngle(found.angle - angle_);
    point_ = found.point;
    angle_ = found.angle;
    lost_ = false;
    frames_lost_ = 0;
    out.tracked = true;
  } else {
    if (lost_ && found.inside) out.residual_ratio = found.residual_ratio;
    // Coast with the body on a decaying relative velocity: the point is hidden or outside, not
    // measured.
    if (!lost_) velocity_ -= body_shift;
    lost_ = true;
    ++frames_lost_;
    point_ = predicted;
    angle_ = predicted_angle;
    velocity_ *= 0.5;
    angular_velocity_ *= 0.5;
  }
  if (out.tracked) out.residual_ratio = found.residual_ratio;
  out.point = found.point;
  out.angle = found.angle;
  return out;
}

void PointPass::Refresh(const cv::Mat& gray, Located* found) {
  if (options_.refresh.policy == TemplateRefresh::kUpdateWithDriftCheck) {
    // Drift control (Matthews, Ishikawa and Baker's template update with correction): the
    // keyframe templates, matched within 2 pixels of the new position, must agree within a pixel
    // before the templates are re-cut there; otherwise the old ones are kept.
    const Located anchor = Locate(gray, keyframe_, found->point, found->angle, 2, 1, 0.0);
    if (anchor.inside && anchor.residual_ratio <= options_.residual.lost_ratio &&
        (anchor.point - found->point).norm() <= 1.0) {
      found->point = anchor.point;
      found->angle = anchor.angle;
      const double texture = current_.texture;
      current_ = CutTemplates(gray, found->point, found->angle, outline_, options_);
      current_.texture = texture;  // residuals stay relative to the keyframe's texture
    }
  } else if (options_.refresh.policy == TemplateRefresh::kUpdateEveryFrame &&
             found->residual_ratio <= options_.refresh.update_residual_ratio) {
    current_ = CutTemplates(gray, found->point, found->angle, outline_, options_);
  }
}

Pass::Pass(int frames)
    : position(frames, Eigen::Vector2d::Zero()),
      angle(frames, 0.0),
      residual_ratio(frames, kInfiniteResidual),
      tracked(frames, 0),
      origin_of(frames, -1) {}

void StepPasses(const std::vector<cv::Mat>& pyramid,
                const std::vector<int>& levels,
                int i,
                int previous,
                int head,
                std::vector<std::optional<PointPass>>* running,
                std::vector<Pass>* passes) {
  Eigen::Vector2d body_shift = Eigen::Vector2d::Zero();  // full-resolution pixels
  const auto step = [&](size_t p) {
    Pass& pass = (*passes)[p];
    pass.Record(i,
                (*running)[p]->Step(pyramid[levels[p]], body_shift / (1 << levels[p])),
                pass.origin_of[previous]);
  };
  if (head >= 0 && (*running)[head]) {
    step(head);
    const Pass& pass = (*passes)[head];
    if (pass.tracked[i] && pass.tracked[previous])
      body_shift = (pass.position[i] - pass.position[previous]) * (1 << levels[head]);
  }
  for (size_t p = 0; p < running->size(); ++p) {
    if (static_cast<int>(p) != head && (*running)[p]) step(p);
  }
}

}  // namespace vmocap::track_internal
