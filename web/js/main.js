// The editor page's entry point (index.html loads it as a module): loads the video info and keys, builds
// the store and its views, and wires the controls, the keyboard and unloading to the actions.

import {deleteAutosave, getInfo, getKeys, putAutosaveOnUnload} from './api.js';
import {$, toast} from './dom.js';
import {createActions} from './actions.js';
import {installAutoPose} from './auto_pose.js';
import {installDepthPanel} from './depth.js';
import {installFloorPanel} from './floor.js';
import {installOverlay, layoutStage} from './overlay.js';
import {installPanels} from './panels.js';
import {ALL_TOPICS, createEditorState, Store, Topic} from './state.js';
import {installStrip} from './strip.js';
import {TrackJob} from './track_job.js';
import {installView3d} from './view3d.js';

function installControls(store, actions, track) {
  const state = store.state;
  $('save').addEventListener('click', actions.save);
  $('track').addEventListener('click', () => track.start());
  $('track-mode').addEventListener('change', (e) => { store.state.trackMode = e.target.value; });
  $('make-keyframe').addEventListener('click', () => actions.makeKeyframe(state.frame));
  $('delete-keyframe').addEventListener('click', () => actions.deleteKeyframe(state.frame));
  $('swap-arms').addEventListener('click', () => actions.swapSides('arms'));
  $('swap-legs').addEventListener('click', () => actions.swapSides('legs'));
  $('first').addEventListener('click', () => actions.setFrame(0));
  $('last').addEventListener('click', () => actions.setFrame(state.info.num_frames - 1));
  $('prev').addEventListener('click', (e) => actions.step(e.shiftKey ? -10 : -1));
  $('next').addEventListener('click', (e) => actions.step(e.shiftKey ? 10 : 1));
  $('prev-key').addEventListener('click', () => actions.jumpKey(-1));
  $('next-key').addEventListener('click', () => actions.jumpKey(1));
  $('play').addEventListener('click', actions.togglePlay);
  $('scrubber').addEventListener('input', (e) => actions.setFrame(Number(e.target.value)));
  const box = $('frame-number');
  box.addEventListener('change', () => { actions.setFrame(Number(box.value)); box.blur(); });
  box.addEventListener('keydown', (e) => { if (e.key === 'Enter') { actions.setFrame(Number(box.value)); box.blur(); } });
  const layers = () => {
    state.showResult = $('show-result').checked;
    state.showOutlines = $('show-outlines').checked;
    store.notify(Topic.LAYERS);
  };
  $('show-result').addEventListener('change', layers);
  $('show-outlines').addEventListener('change', layers);
  // The checkboxes as the page starts (a reload may keep what the user had ticked).
  state.showResult = $('show-result').checked;
  state.showOutlines = $('show-outlines').checked;
  document.addEventListener('keydown', (e) => {
    const typing = e.target instanceof HTMLInputElement && (e.target.type === 'number' || e.target.type === 'text');
    if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 's') { e.preventDefault(); actions.save(); return; }
    if (typing) return;
    const big = e.shiftKey ? 10 : 1;
    switch (e.key) {
      case 'ArrowLeft': actions.step(-big); break;
      case 'ArrowRight': actions.step(big); break;
      case 'Home': actions.setFrame(0); break;
      case 'End': actions.setFrame(state.info.num_frames - 1); break;
      case 'PageUp': actions.jumpKey(-1); break;
      case 'PageDown': actions.jumpKey(1); break;
      case ' ': actions.togglePlay(); break;
      case 'k': case 'K': actions.makeKeyframe(state.frame); break;
      case 'Delete': actions.deleteKeyframe(state.frame); break;
      default: return;
    }
    e.preventDefault();
  });
  window.addEventListener('resize', () => layoutStage(store));
  // Unsaved changes are never lost silently: the browser asks before leaving, and the autosave keeps them.
  window.addEventListener('beforeunload', (e) => {
    if (!state.dirty) return;
    actions.cancelAutosave();
    putAutosaveOnUnload(actions.keysDocument());
    e.preventDefault();
    e.returnValue = '';
  });
  $('banner-close').addEventListener('click', () => $('banner').classList.add('hidden'));
}

// Offers to discard an earlier session's autosave, restored into the page, in favour of keys.json.
function showRestoredBanner(store, actions, savedKeys) {
  $('banner-text').textContent = 'Restored unsaved changes from the autosave of an earlier session. Save to keep them in keys.json.';
  $('banner').classList.remove('hidden');
  $('banner-discard').addEventListener('click', async () => {
    await deleteAutosave();
    actions.loadKeys(savedKeys);
    store.state.dirty = false;
    store.state.saveStatus = 'saved';
    $('banner').classList.add('hidden');
    store.notify(Topic.SAVE, Topic.KEYS, Topic.EXCLUDE);
  });
}

// The page's one store (exported so that tests can read store.renders through import()).
export const store = new Store(createEditorState());

async function main() {
  const state = store.state;
  state.info = await getInfo();
  document.title = `${state.info.video} · vmocap editor`;
  const actions = createActions(store);
  const keys = await getKeys();
  actions.loadKeys(keys.autosave || keys.keys);
  if (keys.autosave) {
    state.dirty = true;
    state.saveStatus = 'restored';
  } else if (!keys.keys) {
    state.saveStatus = 'new';
  }

  // Views, in the order they redraw.
  installOverlay(store, actions);
  installPanels(store, actions);
  installStrip(store, (frame) => actions.setFrame(frame));
  installView3d(store);
  const track = new TrackJob(store, actions.keysDocument);
  installControls(store, actions, track);
  installDepthPanel(store, actions, track);
  installFloorPanel(store, actions);
  installAutoPose(store, actions);
  if (keys.autosave) showRestoredBanner(store, actions, keys.keys);

  store.notify(...ALL_TOPICS);  // every view draws once
  layoutStage(store);
  actions.setFrame(0);
  await track.resume();
  document.body.dataset.ready = 'true';
}

main().catch((e) => toast('Cannot start the editor: ' + e.message, true));
