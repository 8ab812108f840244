// Unit tests of web/js/depth.js (result.json's keyframe_depth, the side a click sets) and of Auto-pose's
// message (web/js/auto_pose.js).
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {autoPoseMessage} from '../../web/js/auto_pose.js';
import {flippedHint, keyframeDepth, keyframeSideDoubts} from '../../web/js/depth.js';
import {trackedMessage} from '../../web/js/track_job.js';

test('keyframe_depth becomes a map by frame of the sides and the guesses; a planar result has none', () => {
  const depth = keyframeDepth({keyframe_depth: [{frame: 0, depth: {r_forearm: 'away', waist: 'toward'},
    margin: {r_forearm: 0.12, waist: 250}, unsure: ['r_forearm']}, {frame: 9, depth: {}}]});
  assert.deepEqual([...depth.keys()], [0, 9]);
  assert.deepEqual(depth.get(0).sides, {r_forearm: 'away', waist: 'toward'});
  assert.deepEqual([...depth.get(0).guesses], ['r_forearm']);
  assert.deepEqual(depth.get(9).sides, {});
  assert.equal(depth.get(9).guesses.size, 0);  // a file written before `unsure`
  assert.equal(keyframeDepth({frames: []}).size, 0);
  assert.equal(keyframeDepth(null).size, 0);
});

test('keyframe_side_doubts becomes a map by frame of the doubtful limb pairs; none without the field', () => {
  const doubts = keyframeSideDoubts({keyframe_side_doubts: [
    {frame: 0, limb: 'arms', keyed_px: 113.2, swapped_px: 43.6}, {frame: 0, limb: 'legs', keyed_px: 98, swapped_px: 23},
    {frame: 75, limb: 'legs', keyed_px: 107, swapped_px: 24}]});
  assert.deepEqual([...doubts.entries()], [[0, ['arms', 'legs']], [75, ['legs']]]);
  assert.equal(keyframeSideDoubts({frames: []}).size, 0);
  assert.equal(keyframeSideDoubts(null).size, 0);
});

test('the toast after a Track names the keyframes whose sides the detector doubts', () => {
  assert.equal(trackedMessage(new Map()), 'Tracking done: the result plays over the video');
  const m = trackedMessage(new Map([[75, ['legs']], [0, ['arms', 'legs']]]));
  assert.match(m, /other way round at keyframes #0 \(arms, legs\), #75 \(legs\): check the labels/);
  assert.match(trackedMessage(new Map([[14, ['arms']]])), /at keyframe #14 \(arms\)/);
});

test('a click flips the hint, else the fit\'s choice; a segment in the plane goes toward', () => {
  assert.equal(flippedHint('away', undefined), 'toward');
  assert.equal(flippedHint('toward', undefined), 'away');
  assert.equal(flippedHint('toward', 'toward'), 'away');
  assert.equal(flippedHint('away', 'toward'), 'away');  // the hint wins over a stale result
  assert.equal(flippedHint(undefined, undefined), 'toward');
});

test('the Auto-pose message names the estimates and any left/right swap', () => {
  const r = {found: true, joints: {a: [0, 0], b: [1, 1]}, estimated: ['head_top'], swapped: {arms: false, legs: true}};
  const text = autoPoseMessage(r);
  assert.match(text, /placed 2 landmarks \(1 estimated: head_top\)/);
  assert.match(text, /legs swapped/);
  assert.doesNotMatch(autoPoseMessage({...r, swapped: {arms: false, legs: false}}), /swapped/);
  assert.match(autoPoseMessage({found: false}), /no person/);
});
