// The export module: every file vmocap writes for other programs and for people to look at, from a
// finished trajectory or point tracks. It comes after the trackers in the data flow and before the
// pipeline (which, with apps/ and the editor, may use it; it uses none of them).
//
//   bvh_export.h     motion.bvh: the model's motion as BVH (centimetres, Y up, T-pose rest)
//   export_rig.h     the skeleton the BVH and glTF exports share (names, T-pose offsets, rotations)
//   tracks_file.h    tracks.json of `vmocap points`: writer and reader
//   model_overlay.h  overlay.mp4: the body model drawn over the video
//   track_overlay.h  the tracked points drawn over the video (`vmocap points --overlay`)
//
// result.json is not here: MotionToJson stays in core/motion_files.h with ReadMotionFile, keys.json
// and truth.json. Those are the contract's files (../shared/docs/CONTRACT.md, docs/FORMATS.md):
// eval, the editor and synth read or write them too (synth writes truth.json with the same writer,
// and comes before export in the data flow), and a format's writer and reader kept side by side
// share one definition of its fields and one round-trip test.
#pragma once

#include "vmocap/export/bvh_export.h"
#include "vmocap/export/export_rig.h"
#include "vmocap/export/model_overlay.h"
#include "vmocap/export/track_overlay.h"
#include "vmocap/export/tracks_file.h"
