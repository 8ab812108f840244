// keys.json (CONTRACT.md's keys format) to and from the editor's keyframes, excluded parts and camera
// (pure logic, no DOM; unit-tested in tests/web).

import {copyJoints, sortedKeyframes} from './trajectory.js';

// The keys.json document of `state` ({info: {video, parts}, camera, keyframes, exclude}): keyframes in
// frame order, excluded parts in the model's part order, "camera" and "exclude" only when set.
export function keysDocument(state) {
  const doc = {version: 1, video: state.info.video, keyframes: []};
  if (state.camera) doc.camera = state.camera;
  for (const frame of sortedKeyframes(state.keyframes)) {
    doc.keyframes.push({frame, joints: state.keyframes.get(frame)});
  }
  if (state.exclude.size) doc.exclude = state.info.parts.filter((p) => state.exclude.has(p));
  return doc;
}

// Reads a keys.json document (or null: nothing yet) into {keyframes, exclude, camera}, copying the joints.
export function parseKeysDocument(doc) {
  const out = {keyframes: new Map(), exclude: new Set(), camera: null};
  if (!doc) return out;
  for (const key of doc.keyframes || []) out.keyframes.set(key.frame, copyJoints(key.joints));
  for (const part of doc.exclude || []) out.exclude.add(part);
  if (doc.camera) out.camera = doc.camera;
  return out;
}
