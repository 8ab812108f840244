// Unit tests of web/js/view3d.js's DOM-free part: which clip time shows a video frame.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {clipTime} from '../../web/js/view3d.js';

test('a video frame maps to its time in the clip, counted from the first tracked frame', () => {
  assert.equal(clipTime(40, 40, 25, 2), 0);
  assert.equal(clipTime(50, 40, 25, 2), 0.4);
});

test('frames outside the tracked range hold the clip at its ends', () => {
  assert.equal(clipTime(10, 40, 25, 2), 0);
  assert.equal(clipTime(200, 40, 25, 2), 2);
});
