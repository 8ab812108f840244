// Depth sides at a keyframe (issue 19): after a Track in 3D mode, result.json's keyframe_depth says which
// way the fit turned each part's segment (toward or away from the camera); the Depth panel shows it per
// part and flips it in one click (button data-testid depth-<part>), which writes the keyframe's depth hint
// (keys.json `depth`, docs/FORMATS.md) and tracks again in 3D. Also the result's other per-keyframe
// verdict, the limbs the detector sees the other way round (keyframeSideDoubts).

import {$} from './dom.js';
import {pretty} from './geometry.js';
import {Topic} from './state.js';

// result.json's keyframe_depth as a Map frame -> {sides: {part: "toward" | "away"}, guesses: Set of the
// parts whose side the fit calls a guess (`unsure`: the other side fits the keys nearly as well)};
// empty for a planar result.
export function keyframeDepth(result) {
  const depth = new Map();
  for (const k of (result && result.keyframe_depth) || [])
    depth.set(k.frame, {sides: {...k.depth}, guesses: new Set(k.unsure || [])});
  return depth;
}

// result.json's keyframe_side_doubts as a Map frame -> the limb pairs ("arms", "legs") the detector sees
// the other way round there: the keys' left and right likely mixed up (docs/FORMATS.md).
export function keyframeSideDoubts(result) {
  const doubts = new Map();
  for (const d of (result && result.keyframe_side_doubts) || [])
    doubts.set(d.frame, [...(doubts.get(d.frame) || []), d.limb]);
  return doubts;
}

// The hint a click sets: the other side of the one the user hinted, else of the one the fit chose;
// "toward" where the segment lies in the image plane (no side chosen).
export function flippedHint(chosen, hint) {
  const current = hint || chosen;
  if (!current) return 'toward';
  return current === 'toward' ? 'away' : 'toward';
}

const ARROW = {toward: '↙ toward', away: '↗ away'};

function renderDepthPanel(state, onFlip) {
  const list = $('depth-list');
  const note = $('depth-note');
  const entry = state.resultDepth && state.resultDepth.get(state.frame);
  const sides = entry && entry.sides;
  const isKey = state.keyframes.has(state.frame);
  list.dataset.run = String(state.resultRun);
  if (!isKey || !sides) {
    list.textContent = '';
    list.dataset.state = 'empty';
    note.textContent = !isKey ? 'Depth sides are shown at a keyframe.'
      : 'Track in 3D mode to see which way each part points in depth here.';
    return;
  }
  list.dataset.state = 'ready';
  note.textContent = 'Which way each part points from its joint (the trunk: its left side); ? marks a guess of the fit. Click to flip it; the track runs again.';
  if (!list.childElementCount) {
    for (const part of state.info.parts) {
      const b = document.createElement('button');
      b.className = 'btn small depth';
      b.dataset.testid = `depth-${part}`;
      b.dataset.part = part;
      b.addEventListener('click', () => onFlip(part));
      list.appendChild(b);
    }
  }
  const hints = state.depth.get(state.frame) || {};
  for (const b of list.children) {
    const part = b.dataset.part;
    const side = sides[part] || 'none';
    const guess = !hints[part] && entry.guesses.has(part);
    b.dataset.side = side;
    b.dataset.hinted = String(!!hints[part]);
    b.dataset.guess = String(guess);
    b.disabled = state.tracking;
    b.textContent = `${pretty(part)}: ${ARROW[side] || 'in plane'}${hints[part] ? ' ●' : guess ? ' ?' : ''}`;
    b.title = (hints[part] ? `Your hint: ${hints[part]}. `
      : guess ? 'A guess of the fit: the other side fits your keys nearly as well. ' : 'Chosen by the fit. ') +
      `Click to make it ${flippedHint(sides[part], hints[part])} and track again in 3D.`;
  }
}

// Subscribes the Depth panel. A click writes the hint into the keyframe and starts a 3D track.
//   actions: {markDirty(...topics)}; track: {start()}
export function installDepthPanel(store, actions, track) {
  const state = store.state;
  const onFlip = (part) => {
    const frame = state.frame;
    if (!state.keyframes.has(frame) || state.tracking) return;
    const entry = state.resultDepth && state.resultDepth.get(frame);
    const sides = (entry && entry.sides) || {};
    const hints = {...(state.depth.get(frame) || {})};
    hints[part] = flippedHint(sides[part], hints[part]);
    state.depth.set(frame, hints);
    actions.markDirty(Topic.KEYS);
    state.trackMode = '3d';
    store.notify(Topic.TRACK);
    track.start();
  };
  store.subscribe('depth-panel', [Topic.FRAME, Topic.KEYS, Topic.RESULT, Topic.TRACK], (s) => renderDepthPanel(s, onFlip));
}
