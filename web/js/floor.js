// The Floor panel: the camera's tilt over the floor that the world frame and the BVH stand on, as
// the last Track found it from the resting feet, or as the user sets it (keys.json's camera_tilt,
// docs/FORMATS.md), which Track then uses.

import {$} from './dom.js';
import {Topic} from './state.js';

// The camera's tilt in result.json's "floor" ({pitch_deg, roll_deg, pitch_sd_deg, roll_sd_deg}: pitch
// positive looking down, roll positive clockwise as seen from behind the camera; docs/FORMATS.md), or
// null without one.
export function tiltOfResult(result) {
  const floor = result && result.floor;
  if (!floor || !Number.isFinite(floor.pitch_deg) || !Number.isFinite(floor.roll_deg)) return null;
  return {pitch_deg: floor.pitch_deg, roll_deg: floor.roll_deg,
          pitch_sd_deg: floor.pitch_sd_deg, roll_sd_deg: floor.roll_sd_deg};
}

// The tilt typed into the panel, within keys.json's ranges (-90 < pitch < 90, -180 <= roll <= 180).
export function clampedTilt(pitch, roll) {
  const p = Number.isFinite(pitch) ? Math.max(-89.9, Math.min(89.9, pitch)) : 0;
  const r = Number.isFinite(roll) ? Math.max(-180, Math.min(180, roll)) : 0;
  return {pitch_deg: p, roll_deg: r};
}

function describe(tilt) {
  const p = tilt.pitch_deg;
  const sd = (v) => (Number.isFinite(v) && v > 0 ? ` (±${v.toFixed(1)})` : '');
  return `${Math.abs(p).toFixed(1)}°${sd(tilt.pitch_sd_deg)} ${p >= 0 ? 'down' : 'up'}, ` +
         `roll ${tilt.roll_deg.toFixed(1)}°${sd(tilt.roll_sd_deg)}`;
}

function renderFloorPanel(state) {
  const given = !!state.cameraTilt;
  const shown = state.cameraTilt || state.resultTilt || {pitch_deg: 0, roll_deg: 0};
  $('tilt-given').checked = given;
  for (const [id, value] of [['tilt-pitch', shown.pitch_deg], ['tilt-roll', shown.roll_deg]]) {
    const input = $(id);
    input.disabled = !given;
    if (document.activeElement !== input) input.value = value.toFixed(1);
  }
  const found = state.resultTilt;
  $('tilt-note').textContent = given
    ? 'Track uses this tilt (saved in keys.json as camera_tilt).'
    : found
      ? `The last Track found the camera ${describe(found)} from the resting feet. Set it here if you know it.`
      : 'Track finds the tilt from the resting feet; set it here if you know it.';
}

// Subscribes the panel and wires its controls.
//   actions: {markDirty(...topics)}
export function installFloorPanel(store, actions) {
  const state = store.state;
  const typed = () => clampedTilt(Number($('tilt-pitch').value), Number($('tilt-roll').value));
  $('tilt-given').addEventListener('change', (e) => {
    state.cameraTilt = e.target.checked ? typed() : null;
    actions.markDirty(Topic.KEYS);
  });
  for (const id of ['tilt-pitch', 'tilt-roll']) {
    $(id).addEventListener('change', () => {
      if (!state.cameraTilt) return;
      state.cameraTilt = typed();
      actions.markDirty(Topic.KEYS);
    });
  }
  store.subscribe('floor-panel', [Topic.KEYS, Topic.RESULT], renderFloorPanel);
}
