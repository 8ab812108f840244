// The per-frame residual/confidence strip under the scrubber (a canvas): the bars, keyframe ticks and
// suggested keyframes are drawn once per change into a cached background; a frame step only redraws the
// playhead over it.

import {$} from './dom.js';
import {stripBars, stripLayout} from './geometry.js';
import {onlyChanged, Topic} from './state.js';

function drawBackground(state, g, width, height) {
  g.clearRect(0, 0, width, height);
  const canvas = $('residual-strip');
  const {margin, usable, x, barWidth} = stripLayout(width, state.info.num_frames);
  if (state.result && state.result.size) {
    for (const bar of stripBars(state.result, height)) {
      g.fillStyle = `hsl(${bar.hue}, 65%, 46%)`;
      g.fillRect(x(bar.frame) - barWidth / 2, height - bar.height, Math.max(1, barWidth - 0.5), bar.height);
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
  canvas.dataset.suggested = state.suggested.join(',');
}

// Subscribes the strip to the store; a click on it seeks there (`seek(fractional frame)`).
export function installStrip(store, seek) {
  const canvas = $('residual-strip');
  const background = document.createElement('canvas');
  let stale = true;
  store.subscribe('strip', [Topic.FRAME, Topic.KEYS, Topic.RESULT, Topic.LAYOUT], (state, changed) => {
    if (!onlyChanged(changed, Topic.FRAME)) stale = true;
    const ratio = window.devicePixelRatio || 1;
    const width = canvas.clientWidth, height = canvas.clientHeight;
    if (!width) return;
    const pixelWidth = Math.round(width * ratio), pixelHeight = Math.round(height * ratio);
    if (stale || canvas.width !== pixelWidth || canvas.height !== pixelHeight) {
      canvas.width = background.width = pixelWidth;
      canvas.height = background.height = pixelHeight;
      const b = background.getContext('2d');
      b.setTransform(ratio, 0, 0, ratio, 0, 0);
      drawBackground(state, b, width, height);
      stale = false;
    }
    const g = canvas.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, canvas.width, canvas.height);
    g.drawImage(background, 0, 0);
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    g.fillStyle = 'rgba(255,255,255,.85)';
    g.fillRect(stripLayout(width, state.info.num_frames).x(state.frame) - 0.75, 0, 1.5, height);
  });
  canvas.addEventListener('click', (e) => {
    const rect = canvas.getBoundingClientRect();
    const t = (e.clientX - rect.left - 7) / Math.max(1, rect.width - 14);
    seek(t * (store.state.info.num_frames - 1));
  });
}
