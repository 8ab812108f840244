// Pure drawing math for the overlay and the residual strip (no DOM; unit-tested in tests/web): landmark
// sides and labels, body outline segments, pixels per metre, the strip's frame positions and bars.

// The colour group of a landmark: 'left', 'right' or 'centre'.
export function side(name) {
  if (name.startsWith('l_')) return 'left';
  if (name.startsWith('r_')) return 'right';
  return 'centre';
}

// A landmark or part name as a label ("l_wrist" -> "l wrist").
export function pretty(name) { return name.replace(/_/g, ' '); }

// Pixels per metre for outlines: the pelvis-neck distance against the model's torso length, or 3/4 of
// the frame height for a 1.7 m person when those two are missing or too close.
//   info: {torso_length_m, height}
export function pixelsPerMetre(joints, info) {
  const p = joints.pelvis, n = joints.neck;
  if (p && n) {
    const d = Math.hypot(n[0] - p[0], n[1] - p[1]);
    if (d > 2) return d / info.torso_length_m;
  }
  return 0.75 * info.height / 1.7;
}

// The ends [A, B] of outline `o` ({a, b, t0, t1}: the fractions t0..t1 of the bone from joint a to b).
export function outlineEnds(o, a, b) {
  const A = [a[0] + o.t0 * (b[0] - a[0]), a[1] + o.t0 * (b[1] - a[1])];
  const B = [a[0] + o.t1 * (b[0] - a[0]), a[1] + o.t1 * (b[1] - a[1])];
  return [A, B];
}

// SVG path data of a tapered segment from A (half-width ra) to B (half-width rb) with round ends; ''
// when A and B coincide.
export function segmentPath(A, B, ra, rb) {
  const dx = B[0] - A[0], dy = B[1] - A[1];
  const len = Math.hypot(dx, dy);
  if (len < 1e-6) return '';
  const nx = -dy / len, ny = dx / len;
  const p = (x, y) => `${x.toFixed(2)} ${y.toFixed(2)}`;
  return `M ${p(A[0] + nx * ra, A[1] + ny * ra)} L ${p(B[0] + nx * rb, B[1] + ny * rb)} ` +
         `A ${rb.toFixed(2)} ${rb.toFixed(2)} 0 0 1 ${p(B[0] - nx * rb, B[1] - ny * rb)} ` +
         `L ${p(A[0] - nx * ra, A[1] - ny * ra)} A ${ra.toFixed(2)} ${ra.toFixed(2)} 0 0 1 ${p(A[0] + nx * ra, A[1] + ny * ra)} Z`;
}

// Below this landmark_confidence (result.json) a tracked limb landmark is drawn as unsure: on the renders
// the limb joints below it are 1.4-4.3 times as far from the truth as the others, and the hand tips
// and toes mostly more; the head's and the trunk's say little (initial-trajectory.md#I24).
export const UNSURE_BELOW = 0.2;
const TRUNK_AND_HEAD = new Set(['head_top', 'neck', 'chest', 'pelvis']);

// Whether result.json's frame `tracked` is unsure of limb landmark `name` (false without the field).
export function unsureLandmark(tracked, name) {
  const sure = tracked && tracked.landmark_confidence;
  return Boolean(sure) && !TRUNK_AND_HEAD.has(name) && typeof sure[name] === 'number' &&
    sure[name] < UNSURE_BELOW;
}

// A landmark is drawn as excluded when every part that ends at it is excluded.
//   outlines: info.outlines; exclude: a Set of part names
export function excludedLandmark(outlines, exclude, name) {
  const parts = outlines.filter((o) => o.b === name && o.t1 === 1).map((o) => o.part);
  return parts.length > 0 && parts.every((p) => exclude.has(p));
}

// The strip's horizontal layout for `numFrames` frames over `width` CSS pixels, aligned with the
// scrubber's thumb travel: {margin, usable, x(frame), barWidth}.
export function stripLayout(width, numFrames) {
  const n = numFrames;
  const margin = 7, usable = width - 2 * margin;
  const x = (f) => margin + (n > 1 ? (usable * f) / (n - 1) : usable / 2);
  const barWidth = Math.max(1, usable / Math.max(1, n - 1));
  return {margin, usable, x, barWidth};
}

// One bar per tracked frame of `result` (a Map frame -> {frame, residual, confidence}) for a strip
// `height` pixels high: [{frame, height, hue}], the height growing with the residual (or with 1 -
// confidence when there is no residual) and the hue from red (0, doubtful) to green (120, confident).
export function stripBars(result, height) {
  const frames = [...result.values()];
  const residuals = frames.map((f) => f.residual).filter((v) => typeof v === 'number');
  const maxResidual = residuals.length ? Math.max(...residuals, 1e-9) : 1;
  return frames.map((f) => {
    const conf = typeof f.confidence === 'number' ? f.confidence
               : typeof f.residual === 'number' ? 1 - f.residual / maxResidual : 1;
    const badness = typeof f.residual === 'number' ? f.residual / maxResidual : 1 - conf;
    const h = 4 + (height - 10) * Math.max(0, Math.min(1, badness));
    return {frame: f.frame, height: h, hue: Math.round(120 * Math.max(0, Math.min(1, conf)))};
  });
}
