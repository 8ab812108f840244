// Compares a detections.json (vmocap detect) with a truth.json (vmocap synth, or ../shared/data/renders):
// the 2D error over the landmarks the detector gives, left/right swaps, and PA-MPJPE of its world
// landmarks over the 12 limb joints; optionally checks limits (the detect_e2e test).
//   node compare_detections.mjs DETECTIONS.json TRUTH.json [--json OUT] [--max-mean-percent P]
//        [--max-median-percent P] [--min-found F]
// Exits 1 when a limit is not met or the detections break the format (a landmark outside the image,
// a score outside 0..1, a frame the truth does not have), 2 on bad arguments.
import fs from 'node:fs';

const LIMB = ['l_shoulder', 'r_shoulder', 'l_elbow', 'r_elbow', 'l_wrist', 'r_wrist', 'l_hip', 'r_hip',
  'l_knee', 'r_knee', 'l_ankle', 'r_ankle'];

function usage(message) {
  console.error(`compare_detections: ${message}`);
  process.exit(2);
}

const args = process.argv.slice(2);
const positional = [];
const options = {};
for (let i = 0; i < args.length; ++i) {
  if (args[i].startsWith('--')) {
    if (i + 1 >= args.length) usage(`${args[i]} needs a value`);
    options[args[i].slice(2)] = args[++i];
  } else {
    positional.push(args[i]);
  }
}
if (positional.length !== 2) usage('expected DETECTIONS.json TRUTH.json');
const detections = JSON.parse(fs.readFileSync(positional[0], 'utf8'));
const truth = JSON.parse(fs.readFileSync(positional[1], 'utf8'));
const truthByFrame = new Map(truth.frames.map((f) => [f.frame, f]));
const width = detections.width;
const height = detections.height;

const problems = [];
const mirror = (name) => name.startsWith('l_') ? 'r_' + name.slice(2) : name.startsWith('r_') ? 'l_' + name.slice(2) : name;
const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);
const sorted = (v) => [...v].sort((a, b) => a - b);
const mean = (v) => v.reduce((s, x) => s + x, 0) / Math.max(v.length, 1);
const quantile = (v, q) => {
  const s = sorted(v);
  return s.length ? s[Math.min(s.length - 1, Math.ceil(q * s.length) - 1)] : NaN;
};

// Returns the mean error after the similarity transform (rotation, scale, translation) that best maps
// `a` onto `b` (Umeyama; the rotation from Horn's quaternion method).
function procrustesError(a, b) {
  const n = a.length;
  const ca = [0, 1, 2].map((k) => mean(a.map((p) => p[k])));
  const cb = [0, 1, 2].map((k) => mean(b.map((p) => p[k])));
  const A = a.map((p) => p.map((x, k) => x - ca[k]));
  const B = b.map((p) => p.map((x, k) => x - cb[k]));
  const S = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  for (let i = 0; i < n; ++i) for (let r = 0; r < 3; ++r) for (let c = 0; c < 3; ++c) S[r][c] += A[i][r] * B[i][c];
  const [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]] = S;
  const N = [
    [xx + yy + zz, yz - zy, zx - xz, xy - yx],
    [yz - zy, xx - yy - zz, xy + yx, zx + xz],
    [zx - xz, xy + yx, -xx + yy - zz, yz + zy],
    [xy - yx, zx + xz, yz + zy, -xx - yy + zz]];
  const q = largestEigenvector(N);
  const [w, x, y, z] = q;
  const R = [
    [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z]];
  const RA = A.map((p) => [0, 1, 2].map((r) => R[r][0] * p[0] + R[r][1] * p[1] + R[r][2] * p[2]));
  let num = 0, den = 0;
  for (let i = 0; i < n; ++i) for (let k = 0; k < 3; ++k) { num += RA[i][k] * B[i][k]; den += A[i][k] * A[i][k]; }
  const s = num / den;
  return mean(RA.map((p, i) => Math.hypot(s * p[0] - B[i][0], s * p[1] - B[i][1], s * p[2] - B[i][2])));
}

// Returns the unit eigenvector of the symmetric 4x4 matrix `M` with the largest eigenvalue (Jacobi).
function largestEigenvector(M) {
  const a = M.map((r) => [...r]);
  const v = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
  for (let sweep = 0; sweep < 50; ++sweep) {
    let off = 0;
    for (let p = 0; p < 4; ++p) for (let q = p + 1; q < 4; ++q) off += a[p][q] * a[p][q];
    if (off < 1e-22) break;
    for (let p = 0; p < 4; ++p) {
      for (let q = p + 1; q < 4; ++q) {
        if (Math.abs(a[p][q]) < 1e-300) continue;
        const theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1), s = t * c;
        for (let k = 0; k < 4; ++k) {
          const akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (let k = 0; k < 4; ++k) {
          const apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (let k = 0; k < 4; ++k) {
          const vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  let best = 0;
  for (let i = 1; i < 4; ++i) if (a[i][i] > a[best][best]) best = i;
  return [0, 1, 2, 3].map((k) => v[k][best]);
}

const errors = [];
const perLandmark = {};
const heights = [];
const pa = [];
let found = 0, swapped = 0;
for (const frame of detections.frames) {
  const t = truthByFrame.get(frame.frame);
  if (!t) { problems.push(`frame ${frame.frame} is not in the truth`); continue; }
  const t2 = t.joints2d || t.joints;
  const names = Object.keys(frame.joints);
  if (names.length === 0) continue;
  ++found;
  const ys = Object.values(t2).map((p) => p[1]);
  heights.push(Math.max(...ys) - Math.min(...ys));
  let direct = 0, mirrored = 0;
  for (const name of names) {
    const [x, y, score] = frame.joints[name];
    if (!(x >= -0.5 && x <= width - 0.5 && y >= -0.5 && y <= height - 0.5)) {
      problems.push(`frame ${frame.frame} ${name} [${x}, ${y}] outside the ${width}x${height} image`);
    }
    if (!(score >= 0 && score <= 1)) problems.push(`frame ${frame.frame} ${name} score ${score}`);
    if (!t2[name]) { problems.push(`truth has no ${name}`); continue; }
    const e = dist([x, y], t2[name]);
    errors.push(e);
    (perLandmark[name] ||= []).push(e);
    direct += e;
    mirrored += dist([x, y], t2[mirror(name)]);
  }
  if (mirrored < direct) ++swapped;
  const t3 = t.joints3d_cam || t.joints3d;
  const w = frame.joints3d_world || {};
  if (t3 && LIMB.every((n) => w[n] && t3[n])) pa.push(procrustesError(LIMB.map((n) => w[n]), LIMB.map((n) => t3[n])));
}

const meanHeight = mean(heights);
const summary = {
  detections: positional[0],
  model: detections.model,
  frames: detections.frames.length,
  found,
  landmarks: Object.keys(perLandmark).length,
  mean_px: mean(errors),
  mean_percent_of_height: (100 * mean(errors)) / meanHeight,
  median_px: quantile(errors, 0.5),
  p95_px: quantile(errors, 0.95),
  body_height_px: meanHeight,
  swapped_frames: swapped,
  pa_mpjpe_mm: pa.length ? 1000 * mean(pa) : null,
  per_landmark_px: Object.fromEntries(Object.entries(perLandmark).map(([k, v]) => [k, +mean(v).toFixed(2)])),
};
console.log(`${summary.model}: ${summary.found}/${summary.frames} frames with a person; 2D over ` +
  `${summary.landmarks} landmarks: mean ${summary.mean_px.toFixed(1)} px ` +
  `(${summary.mean_percent_of_height.toFixed(1)}% of ${meanHeight.toFixed(0)} px body height), ` +
  `median ${summary.median_px.toFixed(1)}, p95 ${summary.p95_px.toFixed(1)}; left/right swapped in ` +
  `${swapped} frames; PA-MPJPE ${summary.pa_mpjpe_mm === null ? 'n/a' : summary.pa_mpjpe_mm.toFixed(0) + ' mm'}`);
if (options.json) fs.writeFileSync(options.json, JSON.stringify(summary, null, 1) + '\n');

const limit = (name, value, bound, less) => {
  if (bound === undefined) return;
  if (less ? !(value <= +bound) : !(value >= +bound)) problems.push(`${name} ${value} beyond the limit ${bound}`);
};
limit('mean % of body height', summary.mean_percent_of_height, options['max-mean-percent'], true);
limit('median % of body height', (100 * summary.median_px) / meanHeight, options['max-median-percent'], true);
limit('share of frames with a person', found / Math.max(summary.frames, 1), options['min-found'], false);
if (problems.length) {
  for (const p of problems.slice(0, 20)) console.error(`FAIL: ${p}`);
  process.exit(1);
}
