// Unit tests of web/js/state.js: the store notifies exactly the views that read what changed.
import assert from 'node:assert/strict';
import {test} from 'node:test';

import {ALL_TOPICS, createEditorState, onlyChanged, Store, Topic} from '../../web/js/state.js';

function storeWithViews() {
  const store = new Store(createEditorState());
  const calls = [];
  store.subscribe('overlay', [Topic.FRAME, Topic.KEYS, Topic.POSE], (s, changed) => calls.push(['overlay', [...changed]]));
  store.subscribe('keyframe-list', [Topic.KEYS], () => calls.push(['keyframe-list']));
  store.subscribe('part-list', [Topic.EXCLUDE], () => calls.push(['part-list']));
  return {store, calls};
}

test('a frame step redraws only the views that read the frame', () => {
  const {store, calls} = storeWithViews();
  store.state.frame = 3;
  store.notify(Topic.FRAME);
  assert.deepEqual(calls, [['overlay', ['frame']]]);
  assert.equal(store.renders.get('overlay'), 1);
  assert.equal(store.renders.get('keyframe-list'), 0);
  assert.equal(store.renders.get('part-list'), 0);
});

test('a view reading several changed topics redraws once, views in subscription order', () => {
  const {store, calls} = storeWithViews();
  store.notify(Topic.POSE, Topic.KEYS, Topic.SAVE);
  assert.deepEqual(calls, [['overlay', ['pose', 'keys', 'save']], ['keyframe-list']]);
});

test('views get the state and the changed topics', () => {
  const store = new Store(createEditorState());
  let seen = null;
  store.subscribe('v', [Topic.RESULT], (state, changed) => { seen = {state, changed}; });
  store.notify(Topic.RESULT);
  assert.equal(seen.state, store.state);
  assert.ok(onlyChanged(seen.changed, Topic.RESULT));
  store.notify(Topic.RESULT, Topic.KEYS);
  assert.ok(!onlyChanged(seen.changed, Topic.RESULT));
});

test('notifying every topic reaches every view once', () => {
  const {store, calls} = storeWithViews();
  store.notify(...ALL_TOPICS);
  assert.deepEqual(calls.map((c) => c[0]), ['overlay', 'keyframe-list', 'part-list']);
});

test('unsubscribing stops a view; unknown topics are refused', () => {
  const {store, calls} = storeWithViews();
  const stop = store.subscribe('extra', [Topic.FRAME], () => calls.push(['extra']));
  stop();
  store.notify(Topic.FRAME);
  assert.deepEqual(calls.map((c) => c[0]), ['overlay']);
  assert.throws(() => store.notify('frames'), /unknown topic frames/);
  assert.throws(() => store.subscribe('bad', ['nope'], () => {}), /view bad: unknown topic nope/);
});

test('the initial state', () => {
  const state = createEditorState();
  assert.equal(state.frame, 0);
  assert.equal(state.saveStatus, 'saved');
  assert.ok(state.keyframes instanceof Map && state.exclude instanceof Set);
  assert.equal(state.result, null);
});
