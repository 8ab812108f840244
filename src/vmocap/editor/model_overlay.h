// What the editor's page needs to draw the body model over a frame from 2D landmarks alone: the
// skeleton lines, simple part outlines (tapered segments sized by the model's part radii) and a
// default pose to start the first keyframe from. All derived from the body model, so the page
// hard-codes no anatomy.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/landmarks.h"

namespace vmocap::editor {

// A skeleton line between two landmarks.
struct SkeletonEdge {
  Landmark from, to;  // `from` is nearer the root
};

// Returns one line per landmark except the pelvis, to the nearer (at rest) of the joint and end
// landmarks of the part it hangs from: shoulders to the neck, hips to the pelvis, elbows to the
// shoulders, the crown to the neck, and so on (19 lines).
std::vector<SkeletonEdge> SkeletonEdges(const BodyModel& model);

// A part's outline as a tapered segment along the line from landmark `a` to landmark `b`: it spans
// the fractions t_start..t_end of that line, with half-widths radius_start_m..radius_end_m (metres,
// the model's left-right radii) at its ends.
struct PartOutline {
  Part part = Part::kWaist;
  Landmark a = Landmark::kPelvis, b = Landmark::kChest;
  double t_start = 0, t_end = 1;
  double radius_start_m = 0, radius_end_m = 0;
};

// Returns the outlines of all 16 parts. Parts without a landmark at one end (the neck's end and the
// head's joint are unmarked) share the neck-to-crown line, split in proportion to their lengths.
std::vector<PartOutline> PartOutlines(const BodyModel& model);

// Returns the distance pelvis-to-neck at rest, metres (the page's pixels-per-metre scale for
// outlines).
double TorsoLengthM(const BodyModel& model);

// Returns the landmark pixels of a relaxed standing pose (arms and legs slightly apart) facing
// `camera`, about three quarters of the image high and centred: where a first keyframe starts when
// there is nothing else to start from.
std::array<Eigen::Vector2d, kNumLandmarks> DefaultLandmarks(const BodyModel& model,
                                                            const PinholeCamera& camera);

}  // namespace vmocap::editor
