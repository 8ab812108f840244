// Where the landmarks are at a frame: the keyframe itself, the tracked result, or interpolated between
// the neighbouring keyframes (pure logic, no DOM; unit-tested in tests/web).
//
// `keyframes` is a Map frame -> {landmark name: [x, y]} (pixels, CONTRACT.md's convention); `result` a
// Map frame -> result.json's frame ({joints, residual, confidence, visible}) or null.

// A deep copy of {name: [x, y]}.
export function copyJoints(joints) {
  const out = {};
  for (const [name, p] of Object.entries(joints)) out[name] = [p[0], p[1]];
  return out;
}

// The landmarks a left-right mix-up of a limb pair moves: those vmocap track's check compares
// (result.json's keyframe_side_doubts) and the hand tips; the shoulders and hips stay with the trunk.
export const SWAPPED_LANDMARKS = {arms: ['elbow', 'wrist', 'hand_tip'], legs: ['knee', 'ankle', 'toe']};

// `joints` with the left and right landmarks of `limb` ("arms" or "legs") exchanged, a landmark placed
// on one side only moving to the other (in place; returns `joints`).
export function swapSides(joints, limb) {
  for (const name of SWAPPED_LANDMARKS[limb]) {
    const l = joints[`l_${name}`], r = joints[`r_${name}`];
    delete joints[`l_${name}`];
    delete joints[`r_${name}`];
    if (r) joints[`l_${name}`] = r;
    if (l) joints[`r_${name}`] = l;
  }
  return joints;
}

// The keyframes' frame numbers in increasing order.
export function sortedKeyframes(keyframes) { return [...keyframes.keys()].sort((a, b) => a - b); }

// The nearest keyframe after `frame` (direction > 0) or before it (direction <= 0), or undefined.
export function adjacentKeyframe(keyframes, frame, direction) {
  const keys = sortedKeyframes(keyframes);
  return direction > 0 ? keys.find((f) => f > frame) : keys.filter((f) => f < frame).pop();
}

// `frame` rounded and clamped to a video of `numFrames` frames.
export function clampFrame(frame, numFrames) {
  return Math.max(0, Math.min(numFrames - 1, Math.round(frame)));
}

// Returns where the landmarks are at `frame` as {joints, source}: the keyframe itself ('key'); else the
// tracked result ('tracked'); else interpolated linearly between the neighbouring keyframes
// ('interpolated': a landmark only one of them places is copied from the nearer one that places it) or
// copied from the only neighbour ('nearest'); else the default pose ('default'). `ignoreKey` leaves that
// frame's own keyframe out (to re-place a landmark). The returned joints may be the stored objects: copy
// them (copyJoints) before editing.
//   state: {keyframes, result, info: {landmarks, default_joints}}
export function trajectoryAt(state, frame, ignoreKey) {
  if (!ignoreKey && state.keyframes.has(frame)) return {joints: state.keyframes.get(frame), source: 'key'};
  const fromResult = state.result && state.result.get(frame);
  const keys = sortedKeyframes(state.keyframes).filter((f) => !(ignoreKey && f === frame));
  const before = keys.filter((f) => f < frame).pop();
  const after = keys.find((f) => f > frame);
  if (fromResult) return {joints: fromResult.joints, source: 'tracked'};
  if (before === undefined && after === undefined) {
    return {joints: state.info.default_joints, source: 'default'};
  }
  const joints = {};
  const a = before !== undefined ? state.keyframes.get(before) : null;
  const b = after !== undefined ? state.keyframes.get(after) : null;
  const t = a && b ? (frame - before) / (after - before) : 0;
  for (const name of state.info.landmarks) {
    const pa = a && a[name], pb = b && b[name];
    if (pa && pb) joints[name] = [pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])];
    else if (pa || pb) {
      // Only one neighbour has it: take the nearer one that does.
      joints[name] = (pa && (!pb || frame - before <= after - frame)) ? [...pa] : [...pb];
    }
  }
  return {joints, source: a && b ? 'interpolated' : 'nearest'};
}
