// Running Track on the server: starting the job, polling its progress into the store, showing the
// progress bar, and loading the result when it is done.

import {getResult, getTrack, postTrack} from './api.js';
import {keyframeDepth, keyframeSideDoubts} from './depth.js';
import {$, toast} from './dom.js';
import {tiltOfResult} from './floor.js';
import {Topic} from './state.js';

// The progress bar, the stage line and the Track button.
function renderProgress(state) {
  $('track').disabled = state.tracking;
  $('track-mode').disabled = state.tracking;
  $('track-mode').value = state.trackMode;
  const status = state.trackStatus;
  if (!status) return;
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

// The toast after a Track: done, and the keyframes whose limbs the detector sees the other way
// round (a Map frame -> ["arms", "legs"], keyframeSideDoubts), which the user should check first.
export function trackedMessage(sideDoubts) {
  const doubts = [...sideDoubts.entries()].sort((a, b) => a[0] - b[0])
    .map(([frame, limbs]) => `#${frame} (${limbs.join(', ')})`);
  if (!doubts.length) return 'Tracking done: the result plays over the video';
  return `Tracking done; the detector sees left and right the other way round at keyframe${doubts.length > 1 ? 's' : ''} ` +
         `${doubts.join(', ')}: check the labels there (Swap L/R in the Frame panel)`;
}

// The tracking job seen from the page. `keysDocument()` gives the keys to track with.
export class TrackJob {
  constructor(store, keysDocument) {
    this.store = store;
    this.keysDocument = keysDocument;
    store.subscribe('progress', [Topic.TRACK], renderProgress);
  }

  // Starts tracking over the current keyframes (unless a job is running or there are none).
  async start() {
    const state = this.store.state;
    if (state.tracking) return;
    if (state.keyframes.size === 0) { toast('Tracking needs keyframes: fit the model at the start and end', true); return; }
    try {
      await postTrack(this.keysDocument(), state.trackMode);
    } catch (e) {
      toast('Track: ' + e.message, true);
      return;
    }
    state.tracking = true;
    this.store.notify(Topic.TRACK);
    this.poll();
  }

  // At start-up: shows the server's job (one started earlier, in another tab or before a reload, keeps
  // running there), follows it while it runs and loads its result if there is one.
  async resume() {
    const state = this.store.state;
    const status = await getTrack();
    state.trackStatus = status;
    if (status.state === 'running') state.tracking = true;
    if (status.mode) state.trackMode = status.mode;
    this.store.notify(Topic.TRACK);
    if (status.state === 'running') this.poll();
    if (status.has_result) await this.loadResult();
  }

  async poll() {
    const state = this.store.state;
    let status;
    try {
      status = await getTrack();
    } catch (e) {
      setTimeout(() => this.poll(), 1000);
      return;
    }
    state.trackStatus = status;
    if (status.state === 'running') {
      this.store.notify(Topic.TRACK);
      setTimeout(() => this.poll(), 250);
      return;
    }
    state.tracking = false;
    this.store.notify(Topic.TRACK);
    if (status.state === 'done') {
      await this.loadResult();
      toast(trackedMessage(state.resultSideDoubts), state.resultSideDoubts.size > 0);
    } else if (status.state === 'failed') {
      toast('Tracking failed: ' + status.message, true);
    }
  }

  // Loads the last result into the store (nothing when the server has none).
  async loadResult() {
    const state = this.store.state;
    let r;
    try { r = await getResult(); } catch (e) { return; }
    state.result = new Map();
    for (const f of r.result.frames) state.result.set(f.frame, f);
    state.resultRun = r.run;
    state.suggested = r.suggested || [];
    state.resultDepth = keyframeDepth(r.result);
    state.resultSideDoubts = keyframeSideDoubts(r.result);
    state.resultTilt = tiltOfResult(r.result);
    state.hasBvh = r.has_bvh;
    this.store.notify(Topic.RESULT);
  }
}
