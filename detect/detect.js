// vmocap detect's page: fetches the job and the frames from the vmocap process that serves it, runs
// MediaPipe Pose on each (pose_detector.js) and posts the raw landmarks back, one frame at a time.
//   GET  job           {model, width, height, frames: [video frame indices], fps}
//   GET  frame/K       the K-th frame of the job as raw RGBA bytes
//   POST ready         after the model has loaded
//   POST result/K      {"landmarks": {image, world} | null, "ms": detector time}
//   POST fail          an error message; the job stops
import {createPoseDetector} from './pose_detector.js';

const post = (path, body) =>
  fetch(path, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});

function fail(error) {
  post('fail', {message: String((error && error.stack) || error)});
}
window.addEventListener('error', (event) => fail(event.message));
window.addEventListener('unhandledrejection', (event) => fail(event.reason));

async function fetchFrame(k, size) {
  const response = await fetch(`frame/${k}`);
  if (!response.ok) throw new Error(`frame ${k}: HTTP ${response.status}`);
  const bytes = new Uint8ClampedArray(await response.arrayBuffer());
  if (bytes.length !== size) throw new Error(`frame ${k}: ${bytes.length} bytes, expected ${size}`);
  return bytes;
}

async function run() {
  const job = await (await fetch('job')).json();
  const detector = await createPoseDetector({
    model: job.model, packageBase: 'pose/', width: job.width, height: job.height, video: true});
  await post('ready', {});
  const size = job.width * job.height * 4;
  // The next frame is fetched (and decoded by vmocap) while this one is detected.
  let next = job.frames.length > 0 ? fetchFrame(0, size) : null;
  for (let k = 0; k < job.frames.length; ++k) {
    const rgba = await next;
    if (k + 1 < job.frames.length) next = fetchFrame(k + 1, size);
    const start = performance.now();
    // Timestamps from the frame index, never the wall clock: the smoothing depends on them, and the
    // output on nothing but the frames.
    const landmarks = await detector.detect(rgba, (job.frames[k] * 1000) / job.fps);
    const ms = performance.now() - start;
    const response = await post(`result/${k}`, {landmarks, ms});
    if (!response.ok) throw new Error(`result ${k}: HTTP ${response.status}`);
  }
  await detector.close();
}

run().catch(fail);
