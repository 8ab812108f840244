// Motions authored in the repository as code (key poses of joint angles with smooth interpolation),
// so the demo and the tests need nothing from outside the repo. Each returns a MotionClip in the
// scene frame (y down, floor at y = 0) with its feet on the floor.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vmocap/body/motion.h"

namespace vmocap {

// Returns the names accepted by BuiltinMotion ("walk", "shelf", "wave").
std::vector<std::string> BuiltinMotionNames();

// Returns the built-in motion `name` (without the "builtin:" prefix), at 30 fps, for a 1.75 m
// person:
//  - "walk": about 150 frames of a natural gait along the scene's -z axis, arms swinging;
//  - "shelf": about 40 frames: reach up to a high shelf, take an object, bend and put it on a low
//  shelf;
//  - "wave": about 75 frames: raise the right hand and wave it in the frontal plane.
// Throws InputError (naming `name`) for any other name.
MotionClip BuiltinMotion(std::string_view name);

}  // namespace vmocap
