// Internal to the 3D keyframe fit: the person's shape parameters and their anthropometric prior.
//
// The shape is 15 numbers shared by every keyframe. Eleven are log factors of a length against its
// prior mean proportion of the height (length = mean * height * exp(s)); four are offsets in units
// of the height (offset = (mean + s) * height). Left and right share every parameter (the model is
// symmetric). The prior holds each proportion of the person's own height near its mean: a
// log-normal (or normal, for offsets) term of ShapePrior::sd, and hard bounds at
// ShapePrior::low/high, so that a length the keyframes cannot see (the hip width of a side view)
// stays human.
#pragma once

#include <ceres/ceres.h>

#include <array>

#include "vmocap/body/body_model.h"

namespace vmocap::keyframe_internal {

enum ShapeParameter : int {
  // Log factors.
  kShapeWaist = 0,      // the hip joints' midpoint to the chest landmark
  kShapeChest,          // the chest landmark to the neck base
  kShapeNeckHead,       // the neck base to the crown (neck and head in the nominal ratio)
  kShapeShoulderWidth,  // shoulder_half_width
  kShapeHipWidth,       // hip_half_width
  kShapeUpperArm,
  kShapeForearm,
  kShapeHand,
  kShapeThigh,
  kShapeShin,
  kShapeFoot,  // ankle to toe (foot_length and foot_drop at the nominal angle)
  // Offsets, units of the height.
  kShapeShoulderDrop,
  kShapeShoulderBack,
  kShapePelvisRise,
  kShapePelvisBack,
  kNumShapeParameters,
};
constexpr int kNumLogShapeParameters = kShapeShoulderDrop;
using Shape = std::array<double, kNumShapeParameters>;

// The prior of one shape parameter, in proportions of the standing height: its mean, its spread
// (log units for lengths, units of the height for offsets) and its hard range.
struct ShapePrior {
  const char* name;
  double mean, sd, low, high;
};
const ShapePrior& PriorOf(int parameter);

// Returns the person of `shape` for a prior of standing height `height_m`; the part radii are
// BodyDimensions::ForHeight(height_m)'s.
BodyDimensions DimensionsFromShape(const double* shape, double height_m);

// What the fit believes of each shape parameter: a mean and a spread, in the parameter's units.
struct ShapeBelief {
  Shape mean{}, sd{};
};
// The anthropometric prior alone: every mean 0 (the table's), every sd the table's.
ShapeBelief PriorBelief();

// Adds to `problem` the belief over `shape` (kNumShapeParameters values): each parameter against
// its mean, in units of its sd, times `px_per_sd`; the standing height held weakly at `height_m`
// (the scale a single view cannot tell; the fit rescales exactly afterwards); and the prior's hard
// ranges.
void AddShapePrior(ceres::Problem* problem,
                   double* shape,
                   const ShapeBelief& belief,
                   double height_m,
                   double px_per_sd);

// How long a keyframe shows one length: its image length at the segment's depth, metres, and the
// spread of that figure (the clicks' and the depth's), metres.
struct SeenLength {
  double metres, sd;
};
using SeenLengths = std::array<std::vector<SeenLength>, kNumLogShapeParameters>;

// Returns `prior` with each length's mean and sd those of its posterior given `seen`: a segment of
// length L turned at random in depth shows L cos(elevation), so every keyframe bounds a length from
// below, sharply where it shows the segment in the image plane, and the anthropometric prior fills
// in what no keyframe shows. The seen lengths are first scaled by the one factor that makes the
// posterior medians a person `height_m` tall (their depths are only known up to that scale).
ShapeBelief PosteriorBelief(const SeenLengths& seen, const ShapeBelief& prior, double height_m);

}  // namespace vmocap::keyframe_internal
