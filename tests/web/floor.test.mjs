// Unit tests of web/js/floor.js: the camera's tilt read from a result's floor, and a typed tilt.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {clampedTilt, tiltOfResult} from '../../web/js/floor.js';

test('a typed tilt is kept within keys.json ranges', () => {
  assert.deepEqual(clampedTilt(95, -200), {pitch_deg: 89.9, roll_deg: -180});
  assert.deepEqual(clampedTilt(NaN, 3), {pitch_deg: 0, roll_deg: 3});
  assert.deepEqual(clampedTilt(5, 0), {pitch_deg: 5, roll_deg: 0});
});

test('result.json\'s floor gives the tilt and how sure it is', () => {
  const result = {floor: {pitch_deg: 5.1, roll_deg: -0.58, pitch_sd_deg: 5.06, roll_sd_deg: 1.96,
                          camera_height_m: 1.149, from: 'feet'}};
  assert.deepEqual(tiltOfResult(result), {pitch_deg: 5.1, roll_deg: -0.58, pitch_sd_deg: 5.06, roll_sd_deg: 1.96});
  assert.equal(tiltOfResult({}), null);
  assert.equal(tiltOfResult(null), null);
  assert.equal(tiltOfResult({floor: {pitch_deg: null, roll_deg: 0}}), null);
});
