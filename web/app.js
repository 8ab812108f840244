// vmocap keyframe editor: the page. Plain JavaScript, no build step, no network beyond its own server.
//
// State: the keyframes the user places (frame -> landmark pixels), excluded parts, and the last tracking
// result from the server. Pixel coordinates follow CONTRACT.md: origin at the centre of the top-left
// pixel, so the SVG overlay's viewBox starts at -0.5.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const $ = (id) => document.getElementById(id);

const state = {
  info: null,            // /api/info
  frame: 0,
  keyframes: new Map(),  // frame -> {name: [x, y]}
  exclude: new Set(),    // part names
  camera: null,          // keys.json "camera", kept as loaded
  result: null,          // Map frame -> {joints, residual, confidence, visible}
  resultRun: 0,
  suggested: [],
  dirty: false,
  selected: null,        // landmark name
  playing: false,
  tracking: false,
};

// ---------------------------------------------------------------- helpers

async function api(method, path, body) {
  const options = {method, headers: {}};
  if (body !== undefined) {
    options.headers['Content-Type'] = 'application/json';
    options.body = JSON.stringify(body);
  }
  const response = await fetch(path, options);
  let data = null;
  try { data = await response.json(); } catch (e) { data = null; }
  if (!response.ok) throw new Error((data && data.error) || `${method} ${path}: HTTP ${response.status}`);
  return data;
}

let toastTimer = 0;
function toast(message, isError) {
  const el = $('toast');
  el.textContent = message;
  el.classList.toggle('error', !!isError);
  el.classList.add('show');
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => el.classList.remove('show'), isError ? 6000 : 2200);
}

function side(name) {
  if (name.startsWith('l_')) return 'left';
  if (name.startsWith('r_')) return 'right';
  return 'centre';
}

function pretty(name) { return name.replace(/_/g, ' '); }
function copyJoints(joints) {
  const out = {};
  for (const [name, p] of Object.entries(joints)) out[name] = [p[0], p[1]];
  return out;
}
function sortedKeyframes() { return [...state.keyframes.keys()].sort((a, b) => a - b); }

// ---------------------------------------------------------------- the current trajectory

// Returns where the landmarks are at `frame` as {joints, source}: the keyframe itself; else the tracked
// result; else interpolated between the neighbouring keyframes (or copied from the nearest one); else the
// default pose. `ignoreKey` leaves that frame's own keyframe out (to re-place a landmark).
function trajectoryAt(frame, ignoreKey) {
  if (!ignoreKey && state.keyframes.has(frame)) return {joints: state.keyframes.get(frame), source: 'key'};
  const fromResult = state.result && state.result.get(frame);
  const keys = sortedKeyframes().filter((f) => !(ignoreKey && f === frame));
  const before = keys.filter((f) => f < frame).pop();
  const after = keys.find((f) => f > frame);
  if (fromResult) return {joints: fromResult.joints, source: 'tracked'};
  if (before === undefined && after === undefined) {
    return {joints: state.info.default_joints, source: 'default'};
  }
  const joints = {};
  const a = before !== undefined ? state.keyframes.get(before) : null;
  const b = after !== undefined ? state.keyframes.get(after) : null;
  const t = a && b ? (frame - before) / (after - before) : 0;
  for (const name of state.info.landmarks) {
    const pa = a && a[name], pb = b && b[name];
    if (pa && pb) joints[name] = [pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])];
    else if (pa || pb) {
      // Only one neighbour has it: take the nearer one that does.
      joints[name] = (pa && (!pb || frame - before <= after - frame)) ? [...pa] : [...pb];
    }
  }
  return {joints, source: a && b ? 'interpolated' : 'nearest'};
}

// ---------------------------------------------------------------- editing

function markDirty() {
  state.dirty = true;
  const el = $('save-state');
  el.dataset.state = 'dirty';
  el.textContent = 'Unsaved changes';
  scheduleAutosave();
}

function markSaved() {
  state.dirty = false;
  const el = $('save-state');
  el.dataset.state = 'saved';
  el.textContent = 'Saved';
}

function makeKeyframe(frame) {
  if (state.keyframes.has(frame)) return state.keyframes.get(frame);
  const start = trajectoryAt(frame);
  const joints = copyJoints(start.joints);
  state.keyframes.set(frame, joints);
  markDirty();
  renderAll();
  toast(`Keyframe ${frame} created from the ${start.source === 'default' ? 'default pose' : start.source + ' trajectory'}`);
  return joints;
}

function deleteKeyframe(frame) {
  if (!state.keyframes.delete(frame)) return;
  markDirty();
  renderAll();
  toast(`Keyframe ${frame} deleted`);
}

function keysDocument() {
  const doc = {version: 1, video: state.info.video, keyframes: []};
  if (state.camera) doc.camera = state.camera;
  for (const frame of sortedKeyframes()) {
    doc.keyframes.push({frame, joints: state.keyframes.get(frame)});
  }
  if (state.exclude.size) doc.exclude = state.info.parts.filter((p) => state.exclude.has(p));
  return doc;
}

function loadKeysDocument(doc) {
  state.keyframes = new Map();
  state.exclude = new Set();
  state.camera = null;
  if (!doc) return;
  for (const key of doc.keyframes || []) state.keyframes.set(key.frame, copyJoints(key.joints));
  for (const part of doc.exclude || []) state.exclude.add(part);
  if (doc.camera) state.camera = doc.camera;
}

let autosaveTimer = 0;
function scheduleAutosave() {
  clearTimeout(autosaveTimer);
  autosaveTimer = setTimeout(async () => {
    if (!state.dirty) return;
    try { await api('PUT', '/api/autosave', keysDocument()); } catch (e) { toast('Autosave failed: ' + e.message, true); }
  }, 1200);
}

async function save() {
  if (state.keyframes.size === 0) { toast('Nothing to save: make a keyframe first', true); return; }
  try {
    const r = await api('PUT', '/api/keys', keysDocument());
    clearTimeout(autosaveTimer);
    markSaved();
    toast(`Saved ${r.keyframes} keyframe${r.keyframes === 1 ? '' : 's'} to ${r.path}`);
  } catch (e) {
    toast('Save failed: ' + e.message, true);
  }
}

// ---------------------------------------------------------------- frames

let frameToken = 0;
const frameUrl = (f) => `/api/frame/${f}.jpg`;

function setFrame(frame) {
  const n = state.info.num_frames;
  frame = Math.max(0, Math.min(n - 1, Math.round(frame)));
  state.frame = frame;
  const token = ++frameToken;
  const url = frameUrl(frame);
  const loader = new Image();
  loader.src = url;
  loader.decode().then(() => {
    if (token === frameToken) $('frame').src = url;
  }, () => {});
  // Warm the browser's cache for the next frames, so stepping and playback do not stutter.
  for (let i = 1; i <= 3 && frame + i < n; ++i) new Image().src = frameUrl(frame + i);
  $('scrubber').value = frame;
  if (document.activeElement !== $('frame-number')) $('frame-number').value = frame;
  $('timecode').textContent = (frame / state.info.fps).toFixed(2) + ' s';
  renderAll();
  return loader;
}

function step(delta) { setFrame(state.frame + delta); }

function jumpKey(direction) {
  const keys = sortedKeyframes();
  const target = direction > 0 ? keys.find((f) => f > state.frame) : keys.filter((f) => f < state.frame).pop();
  if (target !== undefined) setFrame(target);
}

let playTimer = 0;
function togglePlay() {
  state.playing = !state.playing;
  $('play-icon').setAttribute('d', state.playing ? 'M4 3h3v10H4zM9 3h3v10H9z' : 'M5 3v10l8-5z');
  clearTimeout(playTimer);
  if (!state.playing) return;
  const tick = () => {
    if (!state.playing) return;
    const next = state.frame + 1 >= state.info.num_frames ? 0 : state.frame + 1;
    const started = performance.now();
    setFrame(next).decode().catch(() => {}).then(() => {
      const wait = Math.max(0, 1000 / state.info.fps - (performance.now() - started));
      playTimer = setTimeout(tick, wait);
    });
  };
  tick();
}

// ---------------------------------------------------------------- drawing

function el(tag, attrs, parent) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs || {})) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

// Returns pixels per metre for outlines: the pelvis-neck distance against the model's torso length.
function pixelsPerMetre(joints) {
  const p = joints.pelvis, n = joints.neck;
  if (p && n) {
    const d = Math.hypot(n[0] - p[0], n[1] - p[1]);
    if (d > 2) return d / state.info.torso_length_m;
  }
  return 0.75 * state.info.height / 1.7;
}

// A tapered segment from A (half-width ra) to B (half-width rb) with round ends.
function segmentPath(A, B, ra, rb) {
  const dx = B[0] - A[0], dy = B[1] - A[1];
  const len = Math.hypot(dx, dy);
  if (len < 1e-6) return '';
  const nx = -dy / len, ny = dx / len;
  const p = (x, y) => `${x.toFixed(2)} ${y.toFixed(2)}`;
  return `M ${p(A[0] + nx * ra, A[1] + ny * ra)} L ${p(B[0] + nx * rb, B[1] + ny * rb)} ` +
         `A ${rb.toFixed(2)} ${rb.toFixed(2)} 0 0 1 ${p(B[0] - nx * rb, B[1] - ny * rb)} ` +
         `L ${p(A[0] - nx * ra, A[1] - ny * ra)} A ${ra.toFixed(2)} ${ra.toFixed(2)} 0 0 1 ${p(A[0] + nx * ra, A[1] + ny * ra)} Z`;
}

// `visible` (optional, result.json's map): bones towards a landmark the fitted model hides are drawn
// dashed, a guess rather than a measurement.
function drawBody(group, joints, withOutlines, visible) {
  if (withOutlines) {
    const scale = pixelsPerMetre(joints);
    for (const o of state.info.outlines) {
      const a = joints[o.a], b = joints[o.b];
      if (!a || !b) continue;
      const A = [a[0] + o.t0 * (b[0] - a[0]), a[1] + o.t0 * (b[1] - a[1])];
      const B = [a[0] + o.t1 * (b[0] - a[0]), a[1] + o.t1 * (b[1] - a[1])];
      el('path', {d: segmentPath(A, B, o.r0 * scale, o.r1 * scale),
                  class: 'outline' + (state.exclude.has(o.part) ? ' excluded' : ''),
                  'data-part': o.part}, group);
    }
  }
  for (const [from, to] of state.info.skeleton) {
    const a = joints[from], b = joints[to];
    if (!a || !b) continue;
    const cls = ['bone'];
    if (excludedLandmark(to)) cls.push('excluded');
    if (visible && visible[to] === false) cls.push('unseen');
    el('line', {x1: a[0], y1: a[1], x2: b[0], y2: b[1], class: cls.join(' ')}, group);
  }
}

// A landmark is drawn as excluded when every part it ends or starts is excluded.
function excludedLandmark(name) {
  const parts = state.info.outlines.filter((o) => o.b === name && o.t1 === 1).map((o) => o.part);
  return parts.length > 0 && parts.every((p) => state.exclude.has(p));
}

let handleRadius = 6;
function updateHandleRadius() {
  const box = $('frame-box').getBoundingClientRect();
  if (box.width > 0) handleRadius = 6.5 * state.info.width / box.width;
}

function renderOverlay() {
  const svg = $('overlay');
  svg.textContent = '';
  const frame = state.frame;
  const isKey = state.keyframes.has(frame);
  const showOutlines = $('show-outlines').checked;
  const tracked = state.result && state.result.get(frame);
  const showResult = $('show-result').checked && tracked;
  // The tracked result: the main drawing between keyframes, a faint reference on a keyframe.
  const resultGroup = el('g', {class: 'result' + (isKey ? ' behind' : ''), 'data-testid': 'result-overlay'}, svg);
  if (showResult) drawBody(resultGroup, tracked.joints, showOutlines && !isKey, tracked.visible);
  else resultGroup.setAttribute('display', 'none');

  const current = trajectoryAt(frame);
  const shown = isKey || !showResult;
  const bodyGroup = el('g', {class: isKey ? 'mode-key' : 'mode-guess'}, svg);
  if (shown && (isKey || current.source !== 'tracked')) drawBody(bodyGroup, current.joints, showOutlines);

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
  const badge = $('frame-badge');
  const kind = isKey ? 'key' : (tracked ? 'tracked' : current.source);
  badge.className = 'frame-badge' + (isKey ? ' key' : tracked ? ' tracked' : '');
  badge.textContent = `#${frame}  ${isKey ? 'KEYFRAME' : tracked ? 'TRACKED' : current.source.toUpperCase()}`;
  const pill = $('frame-kind');
  pill.className = 'pill' + (isKey ? ' key' : tracked ? ' tracked' : '');
  pill.textContent = isKey ? 'keyframe' : kind;
}

function renderFramePanel() {
  const isKey = state.keyframes.has(state.frame);
  $('make-keyframe').disabled = isKey;
  $('make-keyframe').textContent = isKey ? 'Keyframe' : 'Make keyframe';
  $('delete-keyframe').disabled = !isKey;
  $('frame-hint').textContent = isKey
    ? 'Drag the handles onto the body. Untick a landmark below when it is not visible.'
    : 'Drag a handle (or press K) to make this frame a keyframe, starting from the current trajectory.';
}

function renderKeyframeList() {
  const list = $('keyframe-list');
  list.textContent = '';
  const keys = sortedKeyframes();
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
    if (frame === state.frame) li.className = 'current';
    const placed = Object.keys(state.keyframes.get(frame)).length;
    li.innerHTML = `<span class="k-frame">#${frame}</span><span class="k-info">${(frame / state.info.fps).toFixed(2)} s · ${placed}/20</span>`;
    const del = document.createElement('button');
    del.className = 'btn small danger';
    del.textContent = 'Delete';
    del.title = `Delete keyframe ${frame}`;
    del.addEventListener('click', (e) => { e.stopPropagation(); deleteKeyframe(frame); });
    li.appendChild(del);
    li.addEventListener('click', () => setFrame(frame));
    list.appendChild(li);
  }
  const ticks = $('key-ticks');
  ticks.textContent = '';
  const span = Math.max(1, state.info.num_frames - 1);
  for (const frame of keys) {
    const t = document.createElement('div');
    t.className = 'key-tick' + (frame === state.frame ? ' current' : '');
    t.style.left = `${(100 * frame) / span}%`;
    t.title = `Keyframe ${frame}`;
    t.addEventListener('click', () => setFrame(frame));
    ticks.appendChild(t);
  }
}

function renderLandmarkList() {
  const list = $('landmark-list');
  const isKey = state.keyframes.has(state.frame);
  const joints = isKey ? state.keyframes.get(state.frame) : {};
  if (!list.childElementCount) {
    for (const name of state.info.landmarks) {
      const label = document.createElement('label');
      label.dataset.name = name;
      label.innerHTML = `<input type="checkbox" data-testid="placed-${name}"><span class="dot" style="background: var(--${side(name)})"></span>${pretty(name)}`;
      label.querySelector('input').addEventListener('change', (e) => setPlaced(name, e.target.checked));
      label.addEventListener('mouseenter', () => { state.selected = name; renderOverlay(); });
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

function setPlaced(name, placed) {
  const joints = state.keyframes.get(state.frame);
  if (!joints) return;
  if (placed) {
    const start = trajectoryAt(state.frame, true).joints[name] || state.info.default_joints[name];
    joints[name] = [start[0], start[1]];
  } else {
    delete joints[name];
  }
  markDirty();
  renderAll();
}

function renderPartList() {
  const list = $('part-list');
  if (!list.childElementCount) {
    for (const part of state.info.parts) {
      const label = document.createElement('label');
      label.innerHTML = `<input type="checkbox" data-testid="exclude-${part}">${pretty(part)}`;
      label.querySelector('input').addEventListener('change', (e) => {
        if (e.target.checked) state.exclude.add(part); else state.exclude.delete(part);
        markDirty();
        renderOverlay();
      });
      list.appendChild(label);
    }
  }
  state.info.parts.forEach((part, i) => { list.children[i].querySelector('input').checked = state.exclude.has(part); });
}

// The per-frame residual/confidence strip under the scrubber, aligned with the scrubber's thumb travel.
function renderStrip() {
  const canvas = $('residual-strip');
  const ratio = window.devicePixelRatio || 1;
  const width = canvas.clientWidth, height = canvas.clientHeight;
  if (!width) return;
  canvas.width = Math.round(width * ratio);
  canvas.height = Math.round(height * ratio);
  const g = canvas.getContext('2d');
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  g.clearRect(0, 0, width, height);
  const n = state.info.num_frames;
  const margin = 7, usable = width - 2 * margin;
  const x = (f) => margin + (n > 1 ? (usable * f) / (n - 1) : usable / 2);
  const barWidth = Math.max(1, usable / Math.max(1, n - 1));
  if (state.result && state.result.size) {
    const frames = [...state.result.values()];
    const residuals = frames.map((f) => f.residual).filter((v) => typeof v === 'number');
    const maxResidual = residuals.length ? Math.max(...residuals, 1e-9) : 1;
    for (const f of frames) {
      const conf = typeof f.confidence === 'number' ? f.confidence
                 : typeof f.residual === 'number' ? 1 - f.residual / maxResidual : 1;
      const badness = typeof f.residual === 'number' ? f.residual / maxResidual : 1 - conf;
      const h = 4 + (height - 10) * Math.max(0, Math.min(1, badness));
      g.fillStyle = `hsl(${Math.round(120 * Math.max(0, Math.min(1, conf)))}, 65%, 46%)`;
      g.fillRect(x(f.frame) - barWidth / 2, height - h, Math.max(1, barWidth - 0.5), h);
    }
    canvas.dataset.state = 'ready';
    canvas.dataset.frames = String(state.result.size);
  } else {
    g.fillStyle = '#1b1f27';
    g.fillRect(margin, height / 2 - 1, usable, 2);
    canvas.dataset.state = 'empty';
  }
  g.fillStyle = '#4da3ff';
  for (const f of state.keyframes.keys()) g.fillRect(x(f) - 1, 0, 2, 5);
  for (const f of state.suggested) {
    g.fillStyle = '#f5a623';
    g.beginPath();
    g.moveTo(x(f) - 5, 0); g.lineTo(x(f) + 5, 0); g.lineTo(x(f), 8); g.closePath(); g.fill();
  }
  g.fillStyle = 'rgba(255,255,255,.85)';
  g.fillRect(x(state.frame) - 0.75, 0, 1.5, height);
  canvas.dataset.suggested = state.suggested.join(',');
}

function renderExports() {
  const has = !!state.result;
  $('export-result').classList.toggle('disabled', !has);
  $('export-bvh').classList.toggle('disabled', !(has && state.hasBvh));
}

function renderAll() {
  renderOverlay();
  renderFramePanel();
  renderKeyframeList();
  renderLandmarkList();
  renderStrip();
}

function layoutStage() {
  const stage = $('stage');
  const pad = 28;
  const w = stage.clientWidth - pad, h = stage.clientHeight - pad;
  const aspect = state.info.width / state.info.height;
  let bw = w, bh = w / aspect;
  if (bh > h) { bh = h; bw = h * aspect; }
  const box = $('frame-box');
  box.style.width = `${Math.max(1, Math.floor(bw))}px`;
  box.style.height = `${Math.max(1, Math.floor(bh))}px`;
  updateHandleRadius();
  renderOverlay();
  renderStrip();
}

// ---------------------------------------------------------------- dragging (mouse, pen and touch)

function toImage(event) {
  const svg = $('overlay');
  const point = svg.createSVGPoint();
  point.x = event.clientX;
  point.y = event.clientY;
  const p = point.matrixTransform(svg.getScreenCTM().inverse());
  return [Math.round(p.x * 10) / 10, Math.round(p.y * 10) / 10];
}

function installDragging() {
  const svg = $('overlay');
  let drag = null;
  svg.addEventListener('pointerdown', (event) => {
    const target = event.target;
    if (!target.classList || !target.classList.contains('handle')) return;
    event.preventDefault();
    const name = target.dataset.name;
    const joints = makeKeyframe(state.frame);  // dragging on a non-keyframe makes it one
    if (!joints[name]) return;
    const start = toImage(event);
    drag = {name, pointer: event.pointerId, offset: [joints[name][0] - start[0], joints[name][1] - start[1]], moved: false};
    state.selected = name;
    svg.setPointerCapture(event.pointerId);
    renderOverlay();
    renderLandmarkList();
  });
  svg.addEventListener('pointermove', (event) => {
    if (!drag || event.pointerId !== drag.pointer) return;
    const p = toImage(event);
    const joints = state.keyframes.get(state.frame);
    joints[drag.name] = [p[0] + drag.offset[0], p[1] + drag.offset[1]];
    drag.moved = true;
    renderOverlay();
  });
  const end = (event) => {
    if (!drag || event.pointerId !== drag.pointer) return;
    if (drag.moved) markDirty();
    drag = null;
    renderAll();
  };
  svg.addEventListener('pointerup', end);
  svg.addEventListener('pointercancel', end);
}

// ---------------------------------------------------------------- tracking

async function startTrack() {
  if (state.tracking) return;
  if (state.keyframes.size === 0) { toast('Tracking needs keyframes: fit the model at the start and end', true); return; }
  try {
    await api('POST', '/api/track', keysDocument());
  } catch (e) {
    toast('Track: ' + e.message, true);
    return;
  }
  state.tracking = true;
  $('track').disabled = true;
  pollTrack();
}

function showProgress(status) {
  const bar = $('progress');
  bar.dataset.state = status.state;
  const percent = Math.round(100 * status.progress);
  bar.setAttribute('aria-valuenow', String(percent));
  $('progress-fill').style.width = `${percent}%`;
  const stage = $('track-stage');
  stage.classList.toggle('failed', status.state === 'failed');
  if (status.state === 'running') stage.textContent = `${status.stage} · ${percent}%`;
  else if (status.state === 'done') stage.textContent = status.message || 'Done';
  else if (status.state === 'failed') stage.textContent = 'Failed: ' + status.message;
}

async function pollTrack() {
  let status;
  try {
    status = await api('GET', '/api/track');
  } catch (e) {
    setTimeout(pollTrack, 1000);
    return;
  }
  showProgress(status);
  if (status.state === 'running') { setTimeout(pollTrack, 250); return; }
  state.tracking = false;
  $('track').disabled = false;
  if (status.state === 'done') {
    await loadResult();
    toast('Tracking done: the result plays over the video');
  } else if (status.state === 'failed') {
    toast('Tracking failed: ' + status.message, true);
  }
}

async function loadResult() {
  let r;
  try { r = await api('GET', '/api/result'); } catch (e) { return; }
  state.result = new Map();
  for (const f of r.result.frames) state.result.set(f.frame, f);
  state.resultRun = r.run;
  state.suggested = r.suggested || [];
  state.hasBvh = r.has_bvh;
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
      b.addEventListener('click', () => setFrame(f));
      box.appendChild(b);
    }
  }
  $('strip-legend').innerHTML = '<span><i style="background:hsl(120,65%,46%)"></i>confident</span>' +
    '<span><i style="background:hsl(0,65%,46%)"></i>doubtful (bar height: residual)</span>' +
    '<span><i style="background:#f5a623"></i>suggested keyframe</span><span><i style="background:#4da3ff"></i>keyframe</span>';
  renderExports();
  renderAll();
}

// ---------------------------------------------------------------- start-up

function installControls() {
  $('save').addEventListener('click', save);
  $('track').addEventListener('click', startTrack);
  $('make-keyframe').addEventListener('click', () => makeKeyframe(state.frame));
  $('delete-keyframe').addEventListener('click', () => deleteKeyframe(state.frame));
  $('first').addEventListener('click', () => setFrame(0));
  $('last').addEventListener('click', () => setFrame(state.info.num_frames - 1));
  $('prev').addEventListener('click', (e) => step(e.shiftKey ? -10 : -1));
  $('next').addEventListener('click', (e) => step(e.shiftKey ? 10 : 1));
  $('prev-key').addEventListener('click', () => jumpKey(-1));
  $('next-key').addEventListener('click', () => jumpKey(1));
  $('play').addEventListener('click', togglePlay);
  $('scrubber').addEventListener('input', (e) => setFrame(Number(e.target.value)));
  const box = $('frame-number');
  box.addEventListener('change', () => { setFrame(Number(box.value)); box.blur(); });
  box.addEventListener('keydown', (e) => { if (e.key === 'Enter') { setFrame(Number(box.value)); box.blur(); } });
  $('show-result').addEventListener('change', renderOverlay);
  $('show-outlines').addEventListener('change', renderOverlay);
  $('residual-strip').addEventListener('click', (e) => {
    const canvas = e.currentTarget;
    const rect = canvas.getBoundingClientRect();
    const t = (e.clientX - rect.left - 7) / Math.max(1, rect.width - 14);
    setFrame(t * (state.info.num_frames - 1));
  });
  document.addEventListener('keydown', (e) => {
    const typing = e.target instanceof HTMLInputElement && (e.target.type === 'number' || e.target.type === 'text');
    if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 's') { e.preventDefault(); save(); return; }
    if (typing) return;
    const big = e.shiftKey ? 10 : 1;
    switch (e.key) {
      case 'ArrowLeft': step(-big); break;
      case 'ArrowRight': step(big); break;
      case 'Home': setFrame(0); break;
      case 'End': setFrame(state.info.num_frames - 1); break;
      case 'PageUp': jumpKey(-1); break;
      case 'PageDown': jumpKey(1); break;
      case ' ': togglePlay(); break;
      case 'k': case 'K': makeKeyframe(state.frame); break;
      case 'Delete': deleteKeyframe(state.frame); break;
      default: return;
    }
    e.preventDefault();
  });
  window.addEventListener('resize', layoutStage);
  // Unsaved changes are never lost silently: the browser asks before leaving, and the autosave keeps them.
  window.addEventListener('beforeunload', (e) => {
    if (!state.dirty) return;
    clearTimeout(autosaveTimer);
    fetch('/api/autosave', {method: 'PUT', keepalive: true, headers: {'Content-Type': 'application/json'},
                            body: JSON.stringify(keysDocument())}).catch(() => {});
    e.preventDefault();
    e.returnValue = '';
  });
  $('banner-close').addEventListener('click', () => $('banner').classList.add('hidden'));
}

async function main() {
  state.info = await api('GET', '/api/info');
  const info = state.info;
  document.title = `${info.video} · vmocap editor`;
  $('file-info').textContent = `${info.video} · ${info.width}×${info.height} · ${info.fps.toFixed(2)} fps · ${info.num_frames} frames · ${info.keys_path}`;
  $('overlay').setAttribute('viewBox', `-0.5 -0.5 ${info.width} ${info.height}`);
  $('scrubber').max = info.num_frames - 1;
  $('frame-number').max = info.num_frames - 1;
  $('frame-count').textContent = `/ ${info.num_frames - 1}`;
  const keys = await api('GET', '/api/keys');
  loadKeysDocument(keys.autosave || keys.keys);
  if (keys.autosave) {
    state.dirty = true;
    $('save-state').dataset.state = 'dirty';
    $('save-state').textContent = 'Unsaved changes (restored)';
    $('banner-text').textContent = 'Restored unsaved changes from the autosave of an earlier session. Save to keep them in keys.json.';
    $('banner').classList.remove('hidden');
    $('banner-discard').addEventListener('click', async () => {
      await api('DELETE', '/api/autosave');
      loadKeysDocument(keys.keys);
      markSaved();
      $('banner').classList.add('hidden');
      renderPartList();
      renderAll();
    });
  } else if (!keys.keys) {
    $('save-state').dataset.state = 'new';
    $('save-state').textContent = 'New keys file';
  }
  installControls();
  installDragging();
  renderPartList();
  layoutStage();
  setFrame(0);
  renderExports();
  // A job started earlier (another tab, or before a reload) keeps running on the server.
  const status = await api('GET', '/api/track');
  showProgress(status);
  if (status.state === 'running') { state.tracking = true; $('track').disabled = true; pollTrack(); }
  if (status.has_result) await loadResult();
  document.body.dataset.ready = 'true';
}

main().catch((e) => toast('Cannot start the editor: ' + e.message, true));
