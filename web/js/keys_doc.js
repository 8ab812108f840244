// keys.json (CONTRACT.md's keys format) to and from the editor's keyframes, excluded parts, camera and
// camera tilt (pure logic, no DOM; unit-tested in tests/web).

import {copyJoints, sortedKeyframes} from './trajectory.js';

// The keys.json document of `state` ({info: {video, parts}, camera, cameraTilt, keyframes, exclude,
// depth}): keyframes in frame order with their depth hints where they have some (docs/FORMATS.md),
// excluded parts in the model's part order, "camera", "camera_tilt" and "exclude" only when set.
export function keysDocument(state) {
  const doc = {version: 1, video: state.info.video, keyframes: []};
  if (state.camera) doc.camera = state.camera;
  if (state.cameraTilt) doc.camera_tilt = state.cameraTilt;
  for (const frame of sortedKeyframes(state.keyframes)) {
    const key = {frame, joints: state.keyframes.get(frame)};
    const depth = state.depth && state.depth.get(frame);
    if (depth && Object.keys(depth).length) key.depth = depth;
    doc.keyframes.push(key);
  }
  if (state.exclude.size) doc.exclude = state.info.parts.filter((p) => state.exclude.has(p));
  return doc;
}

// Reads a keys.json document (or null: nothing yet) into {keyframes, exclude, camera, cameraTilt, depth},
// copying the joints and the depth hints (frame -> {part: "toward" | "away"}); the camera and its tilt
// (docs/FORMATS.md's camera_tilt) are kept as read, so that a save does not drop them.
export function parseKeysDocument(doc) {
  const out = {keyframes: new Map(), exclude: new Set(), camera: null, cameraTilt: null, depth: new Map()};
  if (!doc) return out;
  for (const key of doc.keyframes || []) {
    out.keyframes.set(key.frame, copyJoints(key.joints));
    if (key.depth && Object.keys(key.depth).length) out.depth.set(key.frame, {...key.depth});
  }
  for (const part of doc.exclude || []) out.exclude.add(part);
  if (doc.camera) out.camera = doc.camera;
  if (doc.camera_tilt) out.cameraTilt = {...doc.camera_tilt};
  return out;
}
