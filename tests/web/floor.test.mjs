// Unit tests of web/js/floor.js: the camera's tilt read from a result's camera_from_world.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {clampedTilt, tiltOfResult} from '../../web/js/floor.js';

const rad = Math.PI / 180;

// camera_from_world of a camera `pitch` degrees down and `roll` clockwise (world z up), as
// world/ground.cc's UpFromTilt puts the world's up in the camera frame.
function resultWithTilt(pitch, roll) {
  const cp = Math.cos(pitch * rad), sp = Math.sin(pitch * rad), cr = Math.cos(roll * rad), sr = Math.sin(roll * rad);
  const up = [-sr * cp, -cr * cp, -sp];
  return {camera_from_world: {R: [[1, 0, up[0]], [0, 1, up[1]], [0, 0, up[2]]], t: [0, 0, 0]}};
}

test('the tilt comes back from camera_from_world', () => {
  for (const [p, r] of [[0, 0], [8.5, 0], [-4, 2], [30, -10]]) {
    const t = tiltOfResult(resultWithTilt(p, r));
    assert.ok(Math.abs(t.pitch_deg - p) < 1e-9 && Math.abs(t.roll_deg - r) < 1e-9, `${p}, ${r}: ${JSON.stringify(t)}`);
  }
  // The document example of FORMATS.md: a camera 8.6 degrees down.
  const doc = {camera_from_world: {R: [[1, 0, 0], [0, -0.15, -0.99], [0, 0.99, -0.15]], t: [0, 0.8, 3]}};
  assert.ok(Math.abs(tiltOfResult(doc).pitch_deg - 8.6) < 0.1);
  assert.equal(tiltOfResult({}), null);
  assert.equal(tiltOfResult(null), null);
});

test('a typed tilt is kept within keys.json ranges', () => {
  assert.deepEqual(clampedTilt(95, -200), {pitch_deg: 89.9, roll_deg: -180});
  assert.deepEqual(clampedTilt(NaN, 3), {pitch_deg: 0, roll_deg: 3});
  assert.deepEqual(clampedTilt(5, 0), {pitch_deg: 5, roll_deg: 0});
});

test('result.json\'s floor gives the tilt and how sure it is', () => {
  const result = {floor: {pitch_deg: 5.1, roll_deg: -0.58, pitch_sd_deg: 5.06, roll_sd_deg: 1.96,
                          camera_height_m: 1.149, from: 'feet'},
                  ...resultWithTilt(1, 1)};
  assert.deepEqual(tiltOfResult(result), {pitch_deg: 5.1, roll_deg: -0.58, pitch_sd_deg: 5.06, roll_sd_deg: 1.96});
});
