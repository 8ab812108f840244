// Feet on the floor: the vertical shift that grounds the resting feet of a motion, and the foot
// lock that holds a planted foot still by bending its leg. Poses are in the scene frame (ground.h:
// y down, the floor at y = 0), metres.
#pragma once

#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/world/contacts.h"

namespace vmocap {

// Returns per frame the downward shift of the whole body, metres, that puts the lowest foot point
// in contact on the floor: from `feet` and `contacts` (same length) where a frame has a contact,
// interpolated between those frames (held before the first and after the last), and never more
// than the frame's lowest foot point is above the floor (no foot goes below it). Zeros when no
// frame has a contact.
std::vector<double> GroundingShifts(const std::vector<FootMeasure>& feet,
                                    const std::vector<FootContacts>& contacts);

// Options of LockFeet.
struct FootLockOptions {
  // The lock eases in and out over this long before and after each contact, seconds.
  double blend_s = 0.15;

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// Returns `poses` (scene frame, consecutive frames at `fps`) of `model` with each planted foot
// held still: per run of frames where a foot rests on one point (its resting heel or toe; with
// both, the lower, switching only when the other is lower by over a centimetre), that point is
// held at one place on the floor by turning the thigh and shin (two-bone IK, the knee in its bend
// plane; the foot keeps its orientation), easing in and out over FootLockOptions::blend_s. The
// place: the point where it is at a frame in `pinned` (indices into poses, e.g. keyframes) within
// the run, else where the previous run of the same foot left it when the runs touch (heel to toe),
// else its mean position over the run, on the floor. Pinned frames are returned unchanged; a place
// out of the leg's reach gives way mostly along the floor (the reachable point nearest it, height
// weighted over distance along the floor); a foot held by one point is pitched about it where its
// other point would go below the floor (eased in and out like the place), and outside the runs a
// foot below the floor is lifted onto it.
// Calls options.Check().
std::vector<BodyPose> LockFeet(const BodyModel& model,
                               const std::vector<BodyPose>& poses,
                               const std::vector<FootContacts>& contacts,
                               const std::vector<int>& pinned,
                               double fps,
                               const FootLockOptions& options = {});

// Turns the thigh and shin of the leg ending in `foot` (kLFoot or kRFoot) in `pose` so that the
// ankle reaches `ankle_target` (same frame as the pose), the knee staying in its current bend plane
// and the foot keeping its orientation. Returns false when the target was out of reach (the leg
// then points at it, stretched or folded as far as it goes).
bool ReachWithLeg(const BodyModel& model,
                  Part foot,
                  const Eigen::Vector3d& ankle_target,
                  BodyPose* pose);

}  // namespace vmocap
