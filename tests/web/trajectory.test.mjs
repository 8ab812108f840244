// Unit tests of web/js/trajectory.js: the landmarks at a frame from keyframes, the tracked result or the default pose.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {adjacentKeyframe, clampFrame, copyJoints, sortedKeyframes, swapSides, trajectoryAt} from '../../web/js/trajectory.js';

const info = {landmarks: ['head', 'neck', 'l_wrist'], default_joints: {head: [1, 2], neck: [3, 4], l_wrist: [5, 6]}};
const stateWith = (keyframes, result = null) => ({info, keyframes: new Map(keyframes), result: result && new Map(result)});

test('a keyframe is its own trajectory, before the tracked result', () => {
  const key = {head: [10, 20]};
  const state = stateWith([[4, key]], [[4, {joints: {head: [0, 0]}}]]);
  const at = trajectoryAt(state, 4);
  assert.equal(at.source, 'key');
  assert.equal(at.joints, key);
});

test('between keyframes it interpolates linearly', () => {
  const state = stateWith([[0, {head: [0, 0], neck: [10, 10]}], [10, {head: [10, 20], neck: [0, 30]}]]);
  const at = trajectoryAt(state, 3);
  assert.equal(at.source, 'interpolated');
  assert.deepEqual(at.joints, {head: [0 + 0.3 * 10, 0 + 0.3 * 20], neck: [10 + 0.3 * -10, 10 + 0.3 * 20]});
});

test('the same bits as the formula a + t (b - a)', () => {
  const a = [101.7, 33.1], b = [-12.35, 250.9];
  const state = stateWith([[7, {head: a}], [30, {head: b}]]);
  for (let f = 8; f < 30; ++f) {
    const t = (f - 7) / (30 - 7);
    assert.deepEqual(trajectoryAt(state, f).joints.head, [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
  }
});

test('a landmark only one neighbour places is copied from that one', () => {
  const state = stateWith([[0, {head: [0, 0]}], [10, {head: [10, 10], l_wrist: [7, 8]}]]);
  const at = trajectoryAt(state, 1);
  assert.equal(at.source, 'interpolated');
  assert.deepEqual(at.joints.l_wrist, [7, 8]);
  assert.notEqual(at.joints.l_wrist, state.keyframes.get(10).l_wrist, 'a copy, not the keyframe\'s array');
  assert.ok(!('neck' in at.joints), 'a landmark no neighbour places stays absent');
});

test('outside the keyframes it copies the nearest one', () => {
  const state = stateWith([[5, {head: [1, 1]}], [9, {head: [2, 2]}]]);
  assert.deepEqual(trajectoryAt(state, 2), {joints: {head: [1, 1]}, source: 'nearest'});
  assert.deepEqual(trajectoryAt(state, 20), {joints: {head: [2, 2]}, source: 'nearest'});
});

test('the tracked result wins over interpolation, and is returned as stored', () => {
  const tracked = {head: [50, 60]};
  const state = stateWith([[0, {head: [0, 0]}], [10, {head: [10, 10]}]], [[5, {joints: tracked}]]);
  assert.deepEqual(trajectoryAt(state, 5), {joints: tracked, source: 'tracked'});
  assert.equal(trajectoryAt(state, 6).source, 'interpolated', 'frames the result lacks interpolate');
});

test('without keyframes or a result it is the default pose', () => {
  assert.deepEqual(trajectoryAt(stateWith([]), 3), {joints: info.default_joints, source: 'default'});
});

test('ignoreKey leaves the frame\'s own keyframe out', () => {
  const state = stateWith([[0, {head: [0, 0]}], [4, {head: [99, 99]}], [8, {head: [8, 16]}]]);
  assert.deepEqual(trajectoryAt(state, 4, true), {joints: {head: [4, 8]}, source: 'interpolated'});
  assert.deepEqual(trajectoryAt(stateWith([[4, {head: [9, 9]}]]), 4, true).source, 'default');
});

test('keyframes sort numerically; the adjacent keyframe in each direction', () => {
  const keyframes = new Map([[10, {}], [9, {}], [100, {}]]);
  assert.deepEqual(sortedKeyframes(keyframes), [9, 10, 100]);
  assert.equal(adjacentKeyframe(keyframes, 10, 1), 100);
  assert.equal(adjacentKeyframe(keyframes, 10, -1), 9);
  assert.equal(adjacentKeyframe(keyframes, 9, -1), undefined);
  assert.equal(adjacentKeyframe(keyframes, 100, 1), undefined);
});

test('frames are rounded and clamped to the video', () => {
  assert.equal(clampFrame(-3, 10), 0);
  assert.equal(clampFrame(4.6, 10), 5);
  assert.equal(clampFrame(12, 10), 9);
});

test('copyJoints copies the arrays', () => {
  const joints = {head: [1, 2]};
  const copy = copyJoints(joints);
  assert.deepEqual(copy, joints);
  copy.head[0] = 5;
  assert.equal(joints.head[0], 1);
});

test('swapping a keyframe\'s sides exchanges the limb pair\'s far joints only, one-sided ones too', () => {
  const joints = {l_shoulder: [1, 1], r_shoulder: [2, 1], l_elbow: [1, 2], r_elbow: [2, 2], l_wrist: [1, 3],
                  l_knee: [5, 5], r_knee: [6, 5]};
  swapSides(joints, 'arms');
  assert.deepEqual(joints, {l_shoulder: [1, 1], r_shoulder: [2, 1], l_elbow: [2, 2], r_elbow: [1, 2], r_wrist: [1, 3],
                            l_knee: [5, 5], r_knee: [6, 5]});
  swapSides(joints, 'legs');
  assert.deepEqual([joints.l_knee, joints.r_knee], [[6, 5], [5, 5]]);
  swapSides(swapSides(joints, 'arms'), 'arms');  // twice: back where it was
  assert.deepEqual(joints.r_wrist, [1, 3]);
  assert.equal(joints.l_wrist, undefined);
});
