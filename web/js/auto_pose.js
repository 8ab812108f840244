// Auto-pose (issue 21): fills the current frame's landmarks from MediaPipe Pose, run in this page from the
// npm package that `vmocap edit` serves locally (/detector/, the same detect/pose_detector.js that
// `vmocap detect` runs). The server maps the detector's landmarks onto the contract's names (the mapping
// of `vmocap detect`), estimates the four it lacks and checks left and right against the neighbouring
// keyframes; the user then corrects what is wrong. Without the package the button is disabled and says
// what to install.

import {api, frameUrl} from './api.js';
import {$, toast} from './dom.js';
import {Topic} from './state.js';

let detectorPromise = null;
let calls = 0;

function loadScript(src) {
  return new Promise((resolve, reject) => {
    const s = document.createElement('script');
    s.src = src;
    s.onload = resolve;
    s.onerror = () => reject(new Error(`cannot load ${src}`));
    document.head.appendChild(s);
  });
}

// The detector, loaded once on first use: the heavy model (one frame per click; why:
// docs/experiments/detector.md#D4), each frame on its own (no smoothing).
function detector(info) {
  if (!detectorPromise) {
    const {module, package: packageBase} = info.auto_pose;
    detectorPromise = loadScript(packageBase + 'pose.js')
      .then(() => import(module))
      .then((m) => m.createPoseDetector({model: 'heavy', packageBase, width: info.width, height: info.height, video: false}));
    detectorPromise.catch(() => { detectorPromise = null; });
  }
  return detectorPromise;
}

// Frame `frame` as RGBA bytes at the video's size.
async function frameRgba(frame, info) {
  const img = new Image();
  img.src = frameUrl(frame);
  await img.decode();
  const canvas = document.createElement('canvas');
  canvas.width = info.width;
  canvas.height = info.height;
  const context = canvas.getContext('2d', {willReadFrequently: true});
  context.drawImage(img, 0, 0);
  return context.getImageData(0, 0, info.width, info.height).data;
}

// What the last Auto-pose did, in words: the estimated landmarks and any left/right exchange.
export function autoPoseMessage(r) {
  if (!r.found) return 'Auto-pose found no person in this frame.';
  const swapped = [r.swapped.arms && 'arms', r.swapped.legs && 'legs'].filter(Boolean);
  let text = `Auto-pose placed ${Object.keys(r.joints).length} landmarks (${r.estimated.length} estimated: ${r.estimated.join(', ')}).`;
  if (swapped.length) text += ` Left and right ${swapped.join(' and ')} swapped: closer to the neighbouring keyframes.`;
  return text + ' Correct what is wrong.';
}

// Installs the Auto-pose button of the Frame panel.
//   actions: {makeKeyframe(frame) -> joints, keysDocument(), markDirty(...topics)}
export function installAutoPose(store, actions) {
  const state = store.state;
  const info = state.info;
  const button = $('auto-pose');
  const note = document.createElement('p');
  note.className = 'hint';
  note.id = 'auto-pose-note';
  note.dataset.testid = 'auto-pose-note';
  button.parentElement.after(note);
  const available = info.auto_pose && info.auto_pose.available;
  button.disabled = !available;
  button.dataset.state = available ? 'idle' : 'unavailable';
  if (!available) {
    button.title = `Auto-pose needs the npm package @mediapipe/pose: ${info.auto_pose ? info.auto_pose.message : 'not served'}`;
    return;
  }
  button.addEventListener('click', async () => {
    const frame = state.frame;
    button.disabled = true;
    button.dataset.state = 'running';
    note.textContent = 'Running the detector…';
    try {
      const pose = await detector(info);
      const found = await pose.detect(await frameRgba(frame, info), ++calls * 1000);
      const r = found ? await api('POST', '/api/auto-pose', {frame, ...found, keys: actions.keysDocument()})
                      : {found: false};
      if (r.found) {
        const joints = actions.makeKeyframe(frame);
        for (const name of Object.keys(joints)) delete joints[name];
        for (const [name, p] of Object.entries(r.joints)) joints[name] = [Math.round(p[0] * 10) / 10, Math.round(p[1] * 10) / 10];
        actions.markDirty(Topic.KEYS);
      }
      note.textContent = autoPoseMessage(r);
      button.dataset.swapped = r.found ? [r.swapped.arms && 'arms', r.swapped.legs && 'legs'].filter(Boolean).join(' ') : '';
      button.dataset.state = r.found ? 'done' : 'none';
      toast(note.textContent, !r.found);
    } catch (e) {
      button.dataset.state = 'failed';
      note.textContent = 'Auto-pose failed: ' + e.message;
      toast(note.textContent, true);
    } finally {
      button.disabled = false;
    }
  });
}
