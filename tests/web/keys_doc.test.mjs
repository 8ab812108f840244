// Unit tests of web/js/keys_doc.js: keys.json to and from the editor's keyframes, excluded parts and camera.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {keysDocument, parseKeysDocument} from '../../web/js/keys_doc.js';

const info = {video: 'clip/video.mp4', parts: ['torso', 'head', 'l_forearm']};

test('the document lists keyframes in frame order and excluded parts in the model\'s order', () => {
  const state = {info, camera: null, keyframes: new Map([[12, {head: [1, 2]}], [3, {neck: [3, 4]}]]),
                 exclude: new Set(['l_forearm', 'torso'])};
  assert.deepEqual(keysDocument(state), {
    version: 1, video: 'clip/video.mp4',
    keyframes: [{frame: 3, joints: {neck: [3, 4]}}, {frame: 12, joints: {head: [1, 2]}}],
    exclude: ['torso', 'l_forearm'],
  });
});

test('camera and exclude appear only when set', () => {
  const camera = {fov_deg: 60};
  const doc = keysDocument({info, camera, keyframes: new Map(), exclude: new Set()});
  assert.deepEqual(doc, {version: 1, video: info.video, camera, keyframes: []});
  assert.deepEqual(Object.keys(doc), ['version', 'video', 'keyframes', 'camera']);
});

test('parsing copies the joints and round-trips', () => {
  const doc = {version: 1, video: info.video, camera: {fov_deg: 50},
               keyframes: [{frame: 0, joints: {head: [1, 2]}}, {frame: 9, joints: {}}], exclude: ['head']};
  const parsed = parseKeysDocument(doc);
  assert.deepEqual([...parsed.keyframes.keys()], [0, 9]);
  assert.notEqual(parsed.keyframes.get(0).head, doc.keyframes[0].joints.head);
  assert.deepEqual(parsed.exclude, new Set(['head']));
  assert.deepEqual(keysDocument({info, ...parsed}), doc);
});

test('no document is no keyframes', () => {
  assert.deepEqual(parseKeysDocument(null),
                   {keyframes: new Map(), exclude: new Set(), camera: null, cameraTilt: null, depth: new Map()});
  assert.deepEqual(parseKeysDocument({version: 1}).keyframes, new Map());
});

test('depth hints are kept per keyframe and written only where a keyframe has some', () => {
  const doc = {version: 1, video: info.video,
               keyframes: [{frame: 0, joints: {}, depth: {l_forearm: 'toward', waist: 'away'}},
                           {frame: 9, joints: {}, depth: {}}]};
  const parsed = parseKeysDocument(doc);
  assert.deepEqual(parsed.depth, new Map([[0, {l_forearm: 'toward', waist: 'away'}]]));
  assert.notEqual(parsed.depth.get(0), doc.keyframes[0].depth);
  assert.deepEqual(keysDocument({info, ...parsed}).keyframes,
                   [{frame: 0, joints: {}, depth: {l_forearm: 'toward', waist: 'away'}}, {frame: 9, joints: {}}]);
});

test('the camera tilt is kept as read, so that saving keys does not drop it', () => {
  const doc = {version: 1, video: info.video, keyframes: [{frame: 0, joints: {}}],
               camera_tilt: {pitch_deg: 8, roll_deg: -1.5}};
  const parsed = parseKeysDocument(doc);
  assert.deepEqual(parsed.cameraTilt, {pitch_deg: 8, roll_deg: -1.5});
  assert.notEqual(parsed.cameraTilt, doc.camera_tilt);
  assert.deepEqual(keysDocument({info, ...parsed}), doc);
  assert.equal('camera_tilt' in keysDocument({info, ...parseKeysDocument({version: 1})}), false);
});
