// Internal to the 3D keyframe fit: joint limits and the plausibility of a pose, as residuals.
//
// Each residual is how far (radians) one joint angle of a pose lies beyond its range, 0 within it:
// knees and elbows bend one way only and hardly sideways, hips, wrists, ankles, spine, neck and
// head within adult ranges (the head turns at most ~90 degrees either way). The plausibility
// residuals are softer preferences inside those limits (a thigh hardly behind the body, an upper
// arm hardly far behind the shoulders, the toes in front of the pelvis rather than behind it), used
// to choose between depth interpretations. Angles are of a part relative to its parent, in the
// parent's axes (x the subject's left, y down, z back).
#pragma once

#include <array>
#include <span>

#include "vmocap/body/body_model.h"

namespace vmocap::keyframe_internal {

constexpr int kNumLimitResiduals = 41;
constexpr int kNumPlausibilityResiduals = 6;
constexpr int kNumNaturalnessResiduals = 43;
constexpr int kNumPenetrationResiduals = 10;

// Writes the limit residuals of `pose` (radians beyond each range) into `residual`.
void JointLimitResiduals(const BodyPose& pose, double* residual);
// Writes the plausibility residuals of `pose` (radians beyond each preferred range).
void PlausibilityResiduals(const BodyPose& pose, double* residual);
// Writes the naturalness residuals of `pose`: each joint angle against a relaxed pose, in units of
// its usual spread (twists and sideways bends spread little, flexions much).
void NaturalnessResiduals(const BodyPose& pose, double* residual);
// The same residuals part by part: each limit and naturalness residual depends on one part's
// rotation relative to its parent (`q`) alone, so a caller that changes one part recomputes only
// its block. Each writes `part`'s block and returns its end; the whole-pose functions above write
// the blocks in the order of LimitResidualParts() and NaturalnessResidualParts() (all parts but the
// waist).
double* PartLimitResiduals(Part part, const Eigen::Quaterniond& q, double* residual);
double* PartNaturalnessResiduals(Part part, const Eigen::Quaterniond& q, double* residual);
std::span<const Part> LimitResidualParts();
std::span<const Part> NaturalnessResidualParts();

// Writes the penetration residuals of a pose's `kinematics` on `model`: how deep (a fraction of the
// part's radius) each elbow and wrist lies inside the waist's and the chest's solids, and how far
// (a fraction of the hip width) the knees and the ankles cross over, left of right.
void PenetrationResiduals(const BodyModel& model,
                          const BodyKinematics& kinematics,
                          double* residual);

}  // namespace vmocap::keyframe_internal
