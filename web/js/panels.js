// The DOM panels around the frame: transport readouts, the Frame panel, the keyframe list and timeline
// ticks, the landmark and excluded-part checkboxes, the save state, suggestions and exports. Each panel
// subscribes to the topics it shows; a frame step updates the frame-dependent readouts in place and
// rebuilds no list.

import {$} from './dom.js';
import {pretty, side} from './geometry.js';
import {Topic} from './state.js';
import {sortedKeyframes} from './trajectory.js';

// Scrubber, frame number and time code.
function renderTransport(state) {
  const frame = state.frame;
  $('scrubber').value = frame;
  if (document.activeElement !== $('frame-number')) $('frame-number').value = frame;
  $('timecode').textContent = (frame / state.info.fps).toFixed(2) + ' s';
}

function renderPlayButton(state) {
  $('play-icon').setAttribute('d', state.playing ? 'M4 3h3v10H4zM9 3h3v10H9z' : 'M5 3v10l8-5z');
}

function renderFramePanel(state) {
  const isKey = state.keyframes.has(state.frame);
  $('make-keyframe').disabled = isKey;
  $('make-keyframe').textContent = isKey ? 'Keyframe' : 'Make keyframe';
  $('delete-keyframe').disabled = !isKey;
  // The swaps, marked where the last Track's detector sees this keyframe's limbs the other way round.
  const doubts = (isKey && state.resultSideDoubts && state.resultSideDoubts.get(state.frame)) || [];
  for (const limb of ['arms', 'legs']) {
    const button = $(`swap-${limb}`);
    button.disabled = !isKey;
    button.classList.toggle('warn', doubts.includes(limb));
    button.dataset.doubt = String(doubts.includes(limb));
  }
  $('frame-hint').textContent = isKey
    ? 'Drag the handles onto the body. Untick a landmark below when it is not visible.'
    : 'Drag a handle (or press K) to make this frame a keyframe, starting from the current trajectory.';
}

// The keyframe list and the timeline's ticks: rebuilt when the keyframes or the result change (a
// keyframe says how many of its depth sides the last 3D track guessed); a frame step only moves the
// "current" highlight.
function renderKeyframeList(state, changed, actions) {
  const list = $('keyframe-list');
  const ticks = $('key-ticks');
  if (changed.has(Topic.KEYS) || changed.has(Topic.RESULT)) {
    list.textContent = '';
    const keys = sortedKeyframes(state.keyframes);
    $('keyframe-count').textContent = keys.length;
    if (!keys.length) {
      const li = document.createElement('li');
      li.className = 'empty';
      li.textContent = 'No keyframes yet. Fit the model at the start and end frames first.';
      list.appendChild(li);
    }
    for (const frame of keys) {
      const li = document.createElement('li');
      li.dataset.testid = `keyframe-${frame}`;
      li.dataset.frame = frame;
      const placed = Object.keys(state.keyframes.get(frame)).length;
      const depth = state.resultDepth && state.resultDepth.get(frame);
      const guesses = depth ? depth.guesses : new Set();
      li.dataset.guesses = String(guesses.size);
      const doubts = (state.resultSideDoubts && state.resultSideDoubts.get(frame)) || [];
      li.dataset.sideDoubts = doubts.join(' ');
      li.innerHTML = `<span class="k-frame">#${frame}</span><span class="k-info">${(frame / state.info.fps).toFixed(2)} s · ${placed}/20${guesses.size ? ` · ${guesses.size} ?` : ''}${doubts.length ? ' · <span class="k-warn">L/R?</span>' : ''}</span>`;
      const notes = [];
      if (guesses.size) notes.push(`${guesses.size} depth sides here are guesses of the fit (marked ? in the Depth panel)`);
      if (doubts.length) notes.push(`the detector sees the ${doubts.join(' and ')} here the other way round: check their left and right labels`);
      if (notes.length) li.title = notes.join('; ');
      const del = document.createElement('button');
      del.className = 'btn small danger';
      del.textContent = 'Delete';
      del.title = `Delete keyframe ${frame}`;
      del.addEventListener('click', (e) => { e.stopPropagation(); actions.deleteKeyframe(frame); });
      li.appendChild(del);
      li.addEventListener('click', () => actions.setFrame(frame));
      list.appendChild(li);
    }
    ticks.textContent = '';
    const span = Math.max(1, state.info.num_frames - 1);
    for (const frame of keys) {
      const t = document.createElement('div');
      t.className = 'key-tick';
      t.dataset.frame = frame;
      t.style.left = `${(100 * frame) / span}%`;
      t.title = `Keyframe ${frame}`;
      t.addEventListener('click', () => actions.setFrame(frame));
      ticks.appendChild(t);
    }
  }
  for (const li of list.children) {
    if (li.dataset.frame === undefined) continue;
    if (Number(li.dataset.frame) === state.frame) li.className = 'current';
    else li.removeAttribute('class');
  }
  for (const t of ticks.children) t.className = 'key-tick' + (Number(t.dataset.frame) === state.frame ? ' current' : '');
}

// One checkbox per landmark: placed in this keyframe or not (disabled off keyframes).
function renderLandmarkList(state, actions) {
  const list = $('landmark-list');
  const isKey = state.keyframes.has(state.frame);
  const joints = isKey ? state.keyframes.get(state.frame) : {};
  if (!list.childElementCount) {
    for (const name of state.info.landmarks) {
      const label = document.createElement('label');
      label.dataset.name = name;
      label.innerHTML = `<input type="checkbox" data-testid="placed-${name}"><span class="dot" style="background: var(--${side(name)})"></span>${pretty(name)}`;
      label.querySelector('input').addEventListener('change', (e) => actions.setPlaced(name, e.target.checked));
      label.addEventListener('mouseenter', () => actions.select(name));
      list.appendChild(label);
    }
  }
  for (const label of list.children) {
    const input = label.querySelector('input');
    input.disabled = !isKey;
    input.checked = isKey ? !!joints[label.dataset.name] : false;
    label.classList.toggle('selected', label.dataset.name === state.selected);
  }
}

// One checkbox per body part: excluded from the measurement or not.
function renderPartList(state, actions) {
  const list = $('part-list');
  if (!list.childElementCount) {
    for (const part of state.info.parts) {
      const label = document.createElement('label');
      label.innerHTML = `<input type="checkbox" data-testid="exclude-${part}">${pretty(part)}`;
      label.querySelector('input').addEventListener('change', (e) => actions.setExcluded(part, e.target.checked));
      list.appendChild(label);
    }
  }
  state.info.parts.forEach((part, i) => { list.children[i].querySelector('input').checked = state.exclude.has(part); });
}

const SAVE_LABELS = {
  saved: ['saved', 'Saved'],
  dirty: ['dirty', 'Unsaved changes'],
  restored: ['dirty', 'Unsaved changes (restored)'],
  new: ['new', 'New keys file'],
};

function renderSaveState(state) {
  const [dataState, text] = SAVE_LABELS[state.saveStatus];
  const el = $('save-state');
  el.dataset.state = dataState;
  el.textContent = text;
}

function renderExports(state) {
  const has = !!state.result;
  $('export-result').classList.toggle('disabled', !has);
  $('export-bvh').classList.toggle('disabled', !(has && state.hasBvh));
}

// The suggested keyframes of the last result, and the strip's legend once there is a result.
function renderSuggestions(state, actions) {
  if (!state.result) return;
  const box = $('suggest');
  box.textContent = '';
  if (state.suggested.length) {
    const label = document.createElement('span');
    label.textContent = 'Suggested keyframes:';
    box.appendChild(label);
    for (const f of state.suggested) {
      const b = document.createElement('button');
      b.className = 'btn small';
      b.textContent = `#${f}`;
      b.dataset.testid = `suggested-${f}`;
      b.title = 'Low confidence here: another keyframe would help';
      b.addEventListener('click', () => actions.setFrame(f));
      box.appendChild(b);
    }
  }
  $('strip-legend').innerHTML = '<span><i style="background:hsl(120,65%,46%)"></i>confident</span>' +
    '<span><i style="background:hsl(0,65%,46%)"></i>doubtful (bar height: residual)</span>' +
    '<span><i style="background:#f5a623"></i>suggested keyframe</span><span><i style="background:#4da3ff"></i>keyframe</span>';
}

// Subscribes every panel to the store.
//   actions: {setFrame(frame), deleteKeyframe(frame), setPlaced(name, placed), setExcluded(part, excluded),
//             select(name)}
export function installPanels(store, actions) {
  const info = store.state.info;
  $('file-info').textContent = `${info.video} · ${info.width}×${info.height} · ${info.fps.toFixed(2)} fps · ${info.num_frames} frames · ${info.keys_path}`;
  $('scrubber').max = info.num_frames - 1;
  $('frame-number').max = info.num_frames - 1;
  $('frame-count').textContent = `/ ${info.num_frames - 1}`;

  store.subscribe('transport', [Topic.FRAME], renderTransport);
  store.subscribe('play-button', [Topic.PLAY], renderPlayButton);
  store.subscribe('frame-panel', [Topic.FRAME, Topic.KEYS, Topic.RESULT], renderFramePanel);
  store.subscribe('keyframe-list', [Topic.FRAME, Topic.KEYS, Topic.RESULT], (s, changed) => renderKeyframeList(s, changed, actions));
  store.subscribe('landmark-list', [Topic.FRAME, Topic.KEYS, Topic.SELECTED], (s) => renderLandmarkList(s, actions));
  store.subscribe('part-list', [Topic.EXCLUDE], (s) => renderPartList(s, actions));
  store.subscribe('save-state', [Topic.SAVE], renderSaveState);
  store.subscribe('exports', [Topic.RESULT], renderExports);
  store.subscribe('suggestions', [Topic.RESULT], (s) => renderSuggestions(s, actions));
}
