// Unit tests of web/js/geometry.js: the overlay's and the residual strip's drawing math.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {excludedLandmark, outlineEnds, pixelsPerMetre, pretty, segmentPath, side, stripBars, stripLayout,
  UNSURE_BELOW, unsureLandmark} from '../../web/js/geometry.js';

test('landmark sides and labels', () => {
  assert.equal(side('l_wrist'), 'left');
  assert.equal(side('r_ankle'), 'right');
  assert.equal(side('neck'), 'centre');
  assert.equal(pretty('l_upper_arm'), 'l upper arm');
});

test('pixels per metre from the torso, else from the frame height', () => {
  const info = {torso_length_m: 0.5, height: 340};
  assert.equal(pixelsPerMetre({pelvis: [0, 0], neck: [30, 40]}, info), 100);
  assert.equal(pixelsPerMetre({pelvis: [0, 0], neck: [1, 1]}, info), 0.75 * 340 / 1.7, 'too short');
  assert.equal(pixelsPerMetre({neck: [1, 1]}, info), 0.75 * 340 / 1.7, 'missing');
});

test('an outline spans its fraction of the bone', () => {
  assert.deepEqual(outlineEnds({t0: 0.25, t1: 1}, [0, 0], [8, 4]), [[2, 1], [8, 4]]);
});

test('a tapered segment path, empty when its ends coincide', () => {
  assert.equal(segmentPath([0, 0], [10, 0], 2, 1),
               'M 0.00 2.00 L 10.00 1.00 A 1.00 1.00 0 0 1 10.00 -1.00 L 0.00 -2.00 A 2.00 2.00 0 0 1 0.00 2.00 Z');
  assert.equal(segmentPath([3, 3], [3, 3], 2, 1), '');
});

test('a landmark is excluded when every part ending at it is', () => {
  const outlines = [{part: 'l_forearm', a: 'l_elbow', b: 'l_wrist', t1: 1}, {part: 'l_hand', a: 'l_wrist', b: 'l_hand', t1: 1},
                    {part: 'torso', a: 'pelvis', b: 'neck', t1: 1}, {part: 'neck_part', a: 'pelvis', b: 'neck', t1: 0.9}];
  assert.ok(excludedLandmark(outlines, new Set(['l_forearm']), 'l_wrist'));
  assert.ok(!excludedLandmark(outlines, new Set(['l_hand']), 'l_wrist'));
  assert.ok(excludedLandmark(outlines, new Set(['torso']), 'neck'), 'parts ending short of it do not count');
  assert.ok(!excludedLandmark(outlines, new Set(['torso']), 'pelvis'), 'no part ends there');
});

test('the strip spans the scrubber\'s travel', () => {
  const {margin, usable, x, barWidth} = stripLayout(114, 11);
  assert.equal(margin, 7);
  assert.equal(usable, 100);
  assert.equal(x(0), 7);
  assert.equal(x(10), 107);
  assert.equal(barWidth, 10);
  assert.equal(stripLayout(114, 1).x(0), 57, 'one frame sits in the middle');
});

test('bars grow with the residual and turn red with low confidence', () => {
  const result = new Map([[0, {frame: 0, residual: 0, confidence: 1}], [1, {frame: 1, residual: 2, confidence: 0.5}],
                          [2, {frame: 2, residual: 4, confidence: -1}]]);
  assert.deepEqual(stripBars(result, 34), [{frame: 0, height: 4, hue: 120}, {frame: 1, height: 16, hue: 60},
                                           {frame: 2, height: 28, hue: 0}]);
  // Without a confidence, confidence is 1 - residual / max; without a residual, the height is 1 - confidence.
  assert.deepEqual(stripBars(new Map([[5, {frame: 5, residual: 1}], [6, {frame: 6, confidence: 0.25}]]), 14),
                   [{frame: 5, height: 8, hue: 0}, {frame: 6, height: 7, hue: 30}]);
});

test('a tracked landmark is unsure below UNSURE_BELOW, never without landmark_confidence', () => {
  const tracked = {landmark_confidence: {r_wrist: 0.05, l_wrist: 0.8, r_elbow: UNSURE_BELOW, neck: 0.01}};
  assert.equal(unsureLandmark(tracked, 'r_wrist'), true);
  assert.equal(unsureLandmark(tracked, 'l_wrist'), false);
  assert.equal(unsureLandmark(tracked, 'r_elbow'), false, 'at the threshold');
  assert.equal(unsureLandmark(tracked, 'neck'), false, 'the trunk: never drawn unsure');
  assert.equal(unsureLandmark(tracked, 'l_toe'), false, 'not given');
  assert.equal(unsureLandmark({joints: {}}, 'r_wrist'), false, 'no field (an older result.json)');
  assert.equal(unsureLandmark(null, 'r_wrist'), false);
});
