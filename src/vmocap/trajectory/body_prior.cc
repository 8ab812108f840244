// The anthropometric prior of the 3D keyframe fit: shape parameters, their means, spreads, ranges.
#include <algorithm>
#include <cmath>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/body_prior_internal.h"

namespace vmocap::keyframe_internal {
namespace {

// Proportions of the standing height (BodyDimensions::Height). Limbs: joint-centre lengths of adult
// skeletons (Drillis and Contini's thigh, shin and hand; mocap skeletons' shorter upper arm and
// forearm); the means sum to one height. The chest landmark's height and the pelvis and neck marks
// are conventions of whoever places them, so their spreads are wide
// (docs/experiments/keyframes.md#K10).
constexpr ShapePrior kPriors[kNumShapeParameters] = {
    {"waist", 0.190, 0.30, 0.10, 0.28},
    {"chest", 0.075, 0.60, 0.015, 0.20},
    {"neck_head", 0.215, 0.10, 0.16, 0.27},
    {"shoulder_half_width", 0.105, 0.06, 0.085, 0.13},
    {"hip_half_width", 0.044, 0.07, 0.034, 0.062},
    {"upper_arm", 0.165, 0.10, 0.125, 0.215},
    {"forearm", 0.125, 0.10, 0.095, 0.165},
    {"hand", 0.105, 0.08, 0.08, 0.13},
    {"thigh", 0.245, 0.06, 0.20, 0.29},
    {"shin", 0.244, 0.06, 0.20, 0.285},
    {"foot", 0.108, 0.10, 0.08, 0.145},
    {"shoulder_drop", 0.0, 0.03, -0.07, 0.05},
    {"shoulder_back", 0.0, 0.01, -0.03, 0.03},
    {"pelvis_rise", 0.0, 0.03, -0.03, 0.09},
    {"pelvis_back", 0.0, 0.015, -0.04, 0.04},
};
// The nominal split of the neck base to the crown into neck and head, and the foot's angle below
// the horizontal (ankle above the sole per ankle to toe), both BodyDimensions::ForHeight's.
const BodyDimensions kUnitPerson = BodyDimensions::ForHeight(1.0);
const double kNeckShare = kUnitPerson.neck / (kUnitPerson.neck + kUnitPerson.head);
const double kFootAngle = std::atan2(kUnitPerson.foot_drop, kUnitPerson.foot_length);
// Weight of the height against the belief's, pixels per log unit: only fixes the scale, which the
// images cannot (the fit rescales to the height exactly afterwards).
constexpr double kHeightPxPerLog = 1.0;
// Each seen length's likelihood is raised to this power: a limb is not turned at random (a shin
// seen a little foreshortened in every keyframe is mostly a bent knee, not a shorter shin), so each
// keyframe counts as half an observation (chosen on the renders, not measured apart:
// keyframes.md#K10).
constexpr double kTempering = 0.5;
// The narrowest spread of a length's posterior (log units): 1%.
constexpr double kMinLogSd = 0.01;

// The belief's residuals: one per parameter, then log(height / height_m) * kHeightPxPerLog.
struct ShapeBeliefResidual {
  ShapeBelief belief;
  double height_m, px_per_sd;
  bool operator()(const double* shape, double* residual) const {
    for (int i = 0; i < kNumShapeParameters; ++i)
      residual[i] = px_per_sd * (shape[i] - belief.mean[i]) / belief.sd[i];
    const double height = DimensionsFromShape(shape, height_m).Height();
    if (!(height > 0)) return false;
    residual[kNumShapeParameters] = kHeightPxPerLog * std::log(height / height_m);
    return true;
  }
};

// The posterior of one length (a log factor of the prior's mean length `median_m`, log sd `sd`)
// given `seen` lengths scaled by `scale`, on a grid over the prior's range [low_m, high_m]: its
// median (as a log factor) and its sd in log units.
struct LengthPosterior {
  double log_factor, sd;
};
LengthPosterior Posterior(const std::vector<SeenLength>& seen,
                          double scale,
                          double median_m,
                          double sd,
                          double low_m,
                          double high_m) {
  constexpr int kGrid = 200, kTurns = 96;
  std::vector<double> x(kGrid), log_density(kGrid);
  for (int j = 0; j < kGrid; ++j) {
    x[j] = std::log(low_m) + (std::log(high_m) - std::log(low_m)) * j / (kGrid - 1);
    const double length = std::exp(x[j]);
    double d = -0.5 * std::pow((x[j] - std::log(median_m)) / sd, 2);
    for (const SeenLength& s : seen) {
      // p(l | L): the image length of a segment turned by a uniformly random direction, u = |sin
      // elevation| uniform in [0, 1], blurred by the seen length's spread.
      const double l = scale * s.metres, spread = scale * s.sd;
      double p = 0;
      for (int k = 0; k < kTurns; ++k) {
        const double u = (k + 0.5) / kTurns;
        p += std::exp(-0.5 * std::pow((l - length * std::sqrt(1 - u * u)) / spread, 2));
      }
      d += kTempering * std::log(p / kTurns + 1e-300);
    }
    log_density[j] = d;
  }
  const double peak = *std::max_element(log_density.begin(), log_density.end());
  std::vector<double> w(kGrid);
  double total = 0, mean = 0;
  for (int j = 0; j < kGrid; ++j) {
    w[j] = std::exp(log_density[j] - peak);
    total += w[j];
    mean += w[j] * x[j];
  }
  mean /= total;
  double var = 0, cumulative = 0, median = x.back();
  for (int j = 0; j < kGrid; ++j) var += w[j] * std::pow(x[j] - mean, 2);
  for (int j = 0; j < kGrid; ++j) {
    cumulative += w[j];
    if (cumulative >= 0.5 * total) {
      median = x[j];
      break;
    }
  }
  return {median - std::log(median_m), std::sqrt(var / total)};
}

}  // namespace

const ShapePrior& PriorOf(int parameter) {
  VMOCAP_CHECK(parameter >= 0 && parameter < kNumShapeParameters)
      << "shape parameter " << parameter;
  return kPriors[parameter];
}

BodyDimensions DimensionsFromShape(const double* s, double height_m) {
  BodyDimensions d = BodyDimensions::ForHeight(height_m);
  auto length = [&](int i) { return kPriors[i].mean * height_m * std::exp(s[i]); };
  auto offset = [&](int i) { return (kPriors[i].mean + s[i]) * height_m; };
  d.waist = length(kShapeWaist);
  d.chest = length(kShapeChest);
  const double neck_head = length(kShapeNeckHead);
  d.neck = kNeckShare * neck_head;
  d.head = (1 - kNeckShare) * neck_head;
  d.shoulder_half_width = length(kShapeShoulderWidth);
  d.hip_half_width = length(kShapeHipWidth);
  d.upper_arm = length(kShapeUpperArm);
  d.forearm = length(kShapeForearm);
  d.hand = length(kShapeHand);
  d.thigh = length(kShapeThigh);
  d.shin = length(kShapeShin);
  const double foot = length(kShapeFoot);
  d.foot_length = foot * std::cos(kFootAngle);
  d.foot_drop = foot * std::sin(kFootAngle);
  d.shoulder_drop = offset(kShapeShoulderDrop);
  d.shoulder_back = offset(kShapeShoulderBack);
  d.pelvis_rise = offset(kShapePelvisRise);
  d.pelvis_back = offset(kShapePelvisBack);
  return d;
}

ShapeBelief PriorBelief() {
  ShapeBelief b;
  for (int i = 0; i < kNumShapeParameters; ++i) b.sd[i] = kPriors[i].sd;
  return b;
}

void AddShapePrior(ceres::Problem* problem,
                   double* shape,
                   const ShapeBelief& belief,
                   double height_m,
                   double px_per_sd) {
  problem->AddResidualBlock(new ceres::NumericDiffCostFunction<ShapeBeliefResidual,
                                                               ceres::CENTRAL,
                                                               kNumShapeParameters + 1,
                                                               kNumShapeParameters>(
                                new ShapeBeliefResidual{belief, height_m, px_per_sd}),
                            nullptr,
                            shape);
  for (int i = 0; i < kNumShapeParameters; ++i) {
    const ShapePrior& p = kPriors[i];
    const bool log = i < kNumLogShapeParameters;
    problem->SetParameterLowerBound(shape, i, log ? std::log(p.low / p.mean) : p.low - p.mean);
    problem->SetParameterUpperBound(shape, i, log ? std::log(p.high / p.mean) : p.high - p.mean);
  }
}

ShapeBelief PosteriorBelief(const SeenLengths& seen, const ShapeBelief& prior, double height_m) {
  // The posterior of every length at a scale of the seen lengths, and the height it makes.
  auto posterior = [&](double scale) {
    ShapeBelief b = prior;
    for (int i = 0; i < kNumLogShapeParameters; ++i) {
      if (seen[i].empty()) continue;
      const ShapePrior& p = kPriors[i];
      const LengthPosterior post = Posterior(seen[i],
                                             scale,
                                             p.mean * height_m * std::exp(prior.mean[i]),
                                             prior.sd[i],
                                             p.low * height_m,
                                             p.high * height_m);
      b.mean[i] = post.log_factor + prior.mean[i];
      b.sd[i] = post.sd;
    }
    return b;
  };
  auto height = [&](const ShapeBelief& b) {
    return DimensionsFromShape(b.mean.data(), height_m).Height();
  };
  double low = std::log(0.5), high = std::log(2.0);
  for (int step = 0; step < 30; ++step) {
    const double mid = 0.5 * (low + high);
    (height(posterior(std::exp(mid))) < height_m ? low : high) = mid;
  }
  ShapeBelief b = posterior(std::exp(0.5 * (low + high)));
  for (int i = 0; i < kNumLogShapeParameters; ++i) b.sd[i] = std::max(b.sd[i], kMinLogSd);
  return b;
}

}  // namespace vmocap::keyframe_internal
