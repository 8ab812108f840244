// The user's edits and navigation as changes of the store: frame stepping and playback, making and
// deleting keyframes, placing landmarks, excluding parts, selecting, saving and autosaving.

import {putAutosave, putKeys} from './api.js';
import {toast} from './dom.js';
import {keysDocument, parseKeysDocument} from './keys_doc.js';
import {showFrameImage} from './overlay.js';
import {Topic} from './state.js';
import {adjacentKeyframe, clampFrame, copyJoints, swapSides, trajectoryAt} from './trajectory.js';

const AUTOSAVE_DELAY_MS = 1200;

export function createActions(store) {
  const state = store.state;
  let autosaveTimer = 0;
  let playTimer = 0;

  const actions = {
    keysDocument: () => keysDocument(state),

    // Goes to `frame` (rounded and clamped); returns the frame's loading Image.
    setFrame(frame) {
      frame = clampFrame(frame, state.info.num_frames);
      state.frame = frame;
      const loader = showFrameImage(frame, state.info.num_frames);
      store.notify(Topic.FRAME);
      return loader;
    },

    step(delta) { actions.setFrame(state.frame + delta); },

    // Goes to the next (direction > 0) or previous keyframe, if any.
    jumpKey(direction) {
      const target = adjacentKeyframe(state.keyframes, state.frame, direction);
      if (target !== undefined) actions.setFrame(target);
    },

    // Plays from the current frame at the video's rate (looping), each frame shown once decoded.
    togglePlay() {
      state.playing = !state.playing;
      store.notify(Topic.PLAY);
      clearTimeout(playTimer);
      if (!state.playing) return;
      const tick = () => {
        if (!state.playing) return;
        const next = state.frame + 1 >= state.info.num_frames ? 0 : state.frame + 1;
        const started = performance.now();
        actions.setFrame(next).decode().catch(() => {}).then(() => {
          const wait = Math.max(0, 1000 / state.info.fps - (performance.now() - started));
          playTimer = setTimeout(tick, wait);
        });
      };
      tick();
    },

    // Records an edit (`alsoChanged`: the topics it changed) and schedules the autosave.
    markDirty(...alsoChanged) {
      state.dirty = true;
      state.saveStatus = 'dirty';
      actions.scheduleAutosave();
      store.notify(Topic.SAVE, ...alsoChanged);
    },

    scheduleAutosave() {
      clearTimeout(autosaveTimer);
      autosaveTimer = setTimeout(async () => {
        if (!state.dirty) return;
        try { await putAutosave(keysDocument(state)); } catch (e) { toast('Autosave failed: ' + e.message, true); }
      }, AUTOSAVE_DELAY_MS);
    },

    cancelAutosave() { clearTimeout(autosaveTimer); },

    // Replaces the keyframes, their depth hints, excluded parts, camera and camera tilt with those of
    // keys document `doc` (or none).
    loadKeys(doc) {
      const parsed = parseKeysDocument(doc);
      state.keyframes = parsed.keyframes;
      state.depth = parsed.depth;
      state.exclude = parsed.exclude;
      state.camera = parsed.camera;
      state.cameraTilt = parsed.cameraTilt;
    },

    // Makes `frame` a keyframe starting from the current trajectory; returns its joints (the existing
    // ones when it already is a keyframe).
    makeKeyframe(frame) {
      if (state.keyframes.has(frame)) return state.keyframes.get(frame);
      const start = trajectoryAt(state, frame);
      const joints = copyJoints(start.joints);
      state.keyframes.set(frame, joints);
      actions.markDirty(Topic.KEYS);
      toast(`Keyframe ${frame} created from the ${start.source === 'default' ? 'default pose' : start.source + ' trajectory'}`);
      return joints;
    },

    deleteKeyframe(frame) {
      if (!state.keyframes.delete(frame)) return;
      actions.markDirty(Topic.KEYS);
      toast(`Keyframe ${frame} deleted`);
    },

    // Places landmark `name` in the current keyframe (where the trajectory without this keyframe has it)
    // or removes it.
    setPlaced(name, placed) {
      const joints = state.keyframes.get(state.frame);
      if (!joints) return;
      if (placed) {
        const start = trajectoryAt(state, state.frame, true).joints[name] || state.info.default_joints[name];
        joints[name] = [start[0], start[1]];
      } else {
        delete joints[name];
      }
      actions.markDirty(Topic.KEYS);
    },

    // Exchanges the current keyframe's left and right `limb` ("arms" or "legs").
    swapSides(limb) {
      const joints = state.keyframes.get(state.frame);
      if (!joints) return;
      swapSides(joints, limb);
      actions.markDirty(Topic.KEYS);
      toast(`Keyframe ${state.frame}: left and right ${limb} swapped`);
    },

    setExcluded(part, excluded) {
      if (excluded) state.exclude.add(part); else state.exclude.delete(part);
      actions.markDirty(Topic.EXCLUDE);
    },

    select(name) {
      state.selected = name;
      store.notify(Topic.SELECTED);
    },

    // Writes keys.json.
    async save() {
      if (state.keyframes.size === 0) { toast('Nothing to save: make a keyframe first', true); return; }
      try {
        const r = await putKeys(keysDocument(state));
        clearTimeout(autosaveTimer);
        state.dirty = false;
        state.saveStatus = 'saved';
        store.notify(Topic.SAVE);
        toast(`Saved ${r.keyframes} keyframe${r.keyframes === 1 ? '' : 's'} to ${r.path}`);
      } catch (e) {
        toast('Save failed: ' + e.message, true);
      }
    },
  };
  return actions;
}
