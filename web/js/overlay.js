// The frame view: the video frame, the SVG overlay drawn over it (tracked result, current pose, landmark
// handles), the frame-kind badge, the frame's on-screen size, and dragging the handles.
//
// Pixel coordinates follow CONTRACT.md: origin at the centre of the top-left pixel, so the overlay's
// viewBox starts at -0.5.

import {frameUrl} from './api.js';
import {$, svgElement as el} from './dom.js';
import {excludedLandmark, outlineEnds, pixelsPerMetre, pretty, segmentPath, side, unsureLandmark}
  from './geometry.js';
import {Topic} from './state.js';
import {trajectoryAt} from './trajectory.js';

let frameToken = 0;

// Shows frame `frame` once decoded (a later call wins) and warms the cache for the next three frames, so
// stepping and playback do not stutter. Returns the loading Image (playback waits for its decode()).
export function showFrameImage(frame, numFrames) {
  const token = ++frameToken;
  const url = frameUrl(frame);
  const loader = new Image();
  loader.src = url;
  loader.decode().then(() => {
    if (token === frameToken) $('frame').src = url;
  }, () => {});
  for (let i = 1; i <= 3 && frame + i < numFrames; ++i) new Image().src = frameUrl(frame + i);
  return loader;
}

// Fits the frame box into the stage at the video's aspect ratio, then tells the views.
export function layoutStage(store) {
  const info = store.state.info;
  const stage = $('stage');
  const pad = 28;
  const w = stage.clientWidth - pad, h = stage.clientHeight - pad;
  const aspect = info.width / info.height;
  let bw = w, bh = w / aspect;
  if (bh > h) { bh = h; bw = h * aspect; }
  const box = $('frame-box');
  box.style.width = `${Math.max(1, Math.floor(bw))}px`;
  box.style.height = `${Math.max(1, Math.floor(bh))}px`;
  store.notify(Topic.LAYOUT);
}

// `tracked` (optional, result.json's frame): bones towards a landmark the fitted model hides are drawn
// dashed, a guess rather than a measurement; towards one it is unsure of (unsureLandmark), in amber.
function drawBody(state, group, joints, withOutlines, tracked) {
  const visible = tracked && tracked.visible;
  const info = state.info;
  if (withOutlines) {
    const scale = pixelsPerMetre(joints, info);
    for (const o of info.outlines) {
      const a = joints[o.a], b = joints[o.b];
      if (!a || !b) continue;
      const [A, B] = outlineEnds(o, a, b);
      el('path', {d: segmentPath(A, B, o.r0 * scale, o.r1 * scale),
                  class: 'outline' + (state.exclude.has(o.part) ? ' excluded' : ''),
                  'data-part': o.part}, group);
    }
  }
  for (const [from, to] of info.skeleton) {
    const a = joints[from], b = joints[to];
    if (!a || !b) continue;
    const cls = ['bone'];
    if (excludedLandmark(info.outlines, state.exclude, to)) cls.push('excluded');
    if (visible && visible[to] === false) cls.push('unseen');
    if (unsureLandmark(tracked, to)) cls.push('unsure');
    el('line', {x1: a[0], y1: a[1], x2: b[0], y2: b[1], class: cls.join(' ')}, group);
  }
}

// Redraws the whole overlay (it is the part of the page that a frame step changes).
function renderOverlay(state, handleRadius) {
  const svg = $('overlay');
  svg.textContent = '';
  const frame = state.frame;
  const isKey = state.keyframes.has(frame);
  const showOutlines = state.showOutlines;
  const tracked = state.result && state.result.get(frame);
  const showResult = state.showResult && tracked;
  // The tracked result: the main drawing between keyframes, a faint reference on a keyframe.
  const resultGroup = el('g', {class: 'result' + (isKey ? ' behind' : ''), 'data-testid': 'result-overlay'}, svg);
  if (showResult) drawBody(state, resultGroup, tracked.joints, showOutlines && !isKey, tracked);
  else resultGroup.setAttribute('display', 'none');

  const current = trajectoryAt(state, frame);
  const shown = isKey || !showResult;
  const bodyGroup = el('g', {class: isKey ? 'mode-key' : 'mode-guess'}, svg);
  if (shown && (isKey || current.source !== 'tracked')) drawBody(state, bodyGroup, current.joints, showOutlines);

  const handles = el('g', {class: 'handles'}, svg);
  for (const name of state.info.landmarks) {
    const p = current.joints[name];
    const cls = ['handle', side(name)];
    if (!isKey) cls.push('guess');
    if (!p) cls.push('absent');
    if (name === state.selected) cls.push('selected');
    const c = el('circle', {cx: p ? p[0] : -100, cy: p ? p[1] : -100, r: handleRadius * (isKey ? 1 : 0.8),
                            class: cls.join(' '), 'data-testid': `landmark-${name}`, 'data-name': name}, handles);
    el('title', {}, c).textContent = pretty(name);
  }
  if (state.selected && current.joints[state.selected]) {
    const p = current.joints[state.selected];
    const label = el('text', {x: p[0] + handleRadius * 1.6, y: p[1] - handleRadius * 1.2, class: 'label'}, svg);
    label.textContent = pretty(state.selected);
    label.setAttribute('font-size', (11 * handleRadius / 6.5).toFixed(2));
    label.style.fontSize = (11 * handleRadius / 6.5).toFixed(2) + 'px';
  }
}

// The badge on the frame and the pill of the Frame panel: keyframe, tracked, interpolated, ...
function renderFrameKind(state) {
  const frame = state.frame;
  const isKey = state.keyframes.has(frame);
  const tracked = state.result && state.result.get(frame);
  const current = trajectoryAt(state, frame);
  const kind = isKey ? 'key' : (tracked ? 'tracked' : current.source);
  const badge = $('frame-badge');
  badge.className = 'frame-badge' + (isKey ? ' key' : tracked ? ' tracked' : '');
  badge.textContent = `#${frame}  ${isKey ? 'KEYFRAME' : tracked ? 'TRACKED' : current.source.toUpperCase()}`;
  const pill = $('frame-kind');
  pill.className = 'pill' + (isKey ? ' key' : tracked ? ' tracked' : '');
  pill.textContent = isKey ? 'keyframe' : kind;
}

// The pointer's position in image pixels, to 0.1 px.
function toImage(event) {
  const svg = $('overlay');
  const point = svg.createSVGPoint();
  point.x = event.clientX;
  point.y = event.clientY;
  const p = point.matrixTransform(svg.getScreenCTM().inverse());
  return [Math.round(p.x * 10) / 10, Math.round(p.y * 10) / 10];
}

// Dragging a handle (mouse, pen and touch) moves that landmark of the frame's keyframe; dragging on a
// frame that is not a keyframe makes it one first.
function installDragging(store, actions) {
  const state = store.state;
  const svg = $('overlay');
  let drag = null;
  svg.addEventListener('pointerdown', (event) => {
    const target = event.target;
    if (!target.classList || !target.classList.contains('handle')) return;
    event.preventDefault();
    const name = target.dataset.name;
    const joints = actions.makeKeyframe(state.frame);
    if (!joints[name]) return;
    const start = toImage(event);
    drag = {name, pointer: event.pointerId, offset: [joints[name][0] - start[0], joints[name][1] - start[1]], moved: false};
    svg.setPointerCapture(event.pointerId);
    actions.select(name);
  });
  svg.addEventListener('pointermove', (event) => {
    if (!drag || event.pointerId !== drag.pointer) return;
    const p = toImage(event);
    const joints = state.keyframes.get(state.frame);
    joints[drag.name] = [p[0] + drag.offset[0], p[1] + drag.offset[1]];
    drag.moved = true;
    store.notify(Topic.POSE);
  });
  const end = (event) => {
    if (!drag || event.pointerId !== drag.pointer) return;
    if (drag.moved) actions.markDirty();
    drag = null;
  };
  svg.addEventListener('pointerup', end);
  svg.addEventListener('pointercancel', end);
}

// Subscribes the overlay and the frame-kind readouts to the store and installs dragging.
//   actions: {makeKeyframe(frame) -> joints, select(name), markDirty()}
export function installOverlay(store, actions) {
  const info = store.state.info;
  $('overlay').setAttribute('viewBox', `-0.5 -0.5 ${info.width} ${info.height}`);
  let handleRadius = 6;
  store.subscribe('overlay', [Topic.FRAME, Topic.KEYS, Topic.POSE, Topic.EXCLUDE, Topic.RESULT, Topic.SELECTED,
                              Topic.LAYERS, Topic.LAYOUT], (state, changed) => {
    if (changed.has(Topic.LAYOUT)) {
      // Handles keep about the same size on screen whatever the frame's scale.
      const box = $('frame-box').getBoundingClientRect();
      if (box.width > 0) handleRadius = 6.5 * info.width / box.width;
    }
    renderOverlay(state, handleRadius);
  });
  store.subscribe('frame-kind', [Topic.FRAME, Topic.KEYS, Topic.RESULT], renderFrameKind);
  installDragging(store, actions);
}
