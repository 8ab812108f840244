// End-to-end test of `vmocap edit` in Debian's headless chromium (playwright-core, no bundled browser).
// Run by run_e2e.sh, which starts the server on a synthetic clip and passes:
//   VMOCAP_EDIT_URL     the page, http://127.0.0.1:PORT/
//   VMOCAP_KEYS         the keys.json the server edits (checked on disk after Save)
//   VMOCAP_SHOTS        folder for screenshots
//   VMOCAP_E2E_TRACK    "1" to also run Track (needs a working `vmocap track` / pipeline)
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const url = process.env.VMOCAP_EDIT_URL;
const keysPath = process.env.VMOCAP_KEYS;
const shots = process.env.VMOCAP_SHOTS || os.tmpdir();
const withTrack = process.env.VMOCAP_E2E_TRACK === '1';
assert.ok(url && keysPath, 'VMOCAP_EDIT_URL and VMOCAP_KEYS must be set');

const byTestId = (id) => `[data-testid="${id}"]`;
const log = (...a) => console.log('[e2e]', ...a);

// Waits for the tracking run after `run` to end, and returns its result's run number.
async function waitForRunAfter(page, run) {
  let status;
  for (let i = 0; i < 480; ++i) {
    status = await page.evaluate(() => fetch('/api/track').then((x) => x.json()));
    if (status.run > run && status.state !== 'running') break;
    await page.waitForTimeout(500);
  }
  assert.equal(status.state, 'done', `tracking ended: ${status.message}`);
  await page.waitForFunction((r) => Number(document.querySelector('#depth-list').dataset.run) === r, status.run);
  return status.run;
}

// Track in 3D, then at the first keyframe flip one part's depth side: the hint lands in the keys and the
// re-track follows it.
async function depthButtonFlipsTheSide(page, info) {
  const first = JSON.parse(fs.readFileSync(keysPath, 'utf8')).keyframes[0].frame;
  let run = (await page.evaluate(() => fetch('/api/track').then((x) => x.json()))).run;
  await page.locator(byTestId('track-mode')).selectOption('3d');
  await page.locator(byTestId('track')).click();
  run = await waitForRunAfter(page, run);
  await page.locator(byTestId('frame-number')).fill(String(first));
  await page.locator(byTestId('frame-number')).press('Enter');
  await page.waitForSelector(`${byTestId('depth-list')}[data-state="ready"]`);
  const sides = await page.evaluate(() => Object.fromEntries(
    [...document.querySelectorAll('#depth-list button')].map((b) => [b.dataset.part, b.dataset.side])));
  assert.deepEqual(Object.keys(sides), info.parts, 'one depth button per part');
  // The guesses marked are result.json's (keyframe_depth's unsure parts) and have a side.
  const marked = await page.evaluate(() =>
    [...document.querySelectorAll('#depth-list button[data-guess="true"]')].map((b) => b.dataset.part));
  const result = await page.evaluate(() => fetch('/api/result').then((x) => x.json()));
  const entry = result.result.keyframe_depth.find((k) => k.frame === first);
  assert.ok(entry.unsure.length > 0, `the side view's exact keys leave some side open: ${JSON.stringify(entry)}`);
  assert.deepEqual(marked, info.parts.filter((p) => entry.unsure.includes(p)), 'guesses marked');
  for (const p of marked) assert.notEqual(sides[p], 'none', `${p} is a guess with a side`);
  assert.equal(await page.locator(byTestId(`keyframe-${first}`)).getAttribute('data-guesses'),
               String(entry.unsure.length), 'the keyframe list counts the guesses');
  // The right forearm when the fit gave it a side, else the first part that has one.
  const part = sides.r_forearm !== 'none' ? 'r_forearm' : Object.keys(sides).find((p) => sides[p] !== 'none');
  assert.ok(part, `some part leaves the image plane: ${JSON.stringify(sides)}`);
  const expected = sides[part] === 'toward' ? 'away' : 'toward';
  const button = page.locator(byTestId(`depth-${part}`));
  await button.click();
  run = await waitForRunAfter(page, run);
  assert.equal(await button.getAttribute('data-side'), expected, `depth-${part} after the re-track`);
  assert.equal(await button.getAttribute('data-hinted'), 'true');
  await page.locator(byTestId('save')).click();
  await page.waitForSelector(`${byTestId('save-state')}[data-state="saved"]`);
  const saved = JSON.parse(fs.readFileSync(keysPath, 'utf8')).keyframes.find((k) => k.frame === first);
  assert.equal(saved.depth && saved.depth[part], expected, `hint saved: ${JSON.stringify(saved.depth)}`);
  log(`depth-${part}: ${sides[part]} -> ${expected}, saved and re-tracked (run ${run})`);
  await page.screenshot({ path: path.join(shots, 'editor_depth.png') });
}

// Auto-pose on a frame that is not a keyframe fills its 20 landmarks (skipped without the npm package).
async function autoPoseFillsTheFrame(page, info) {
  const button = page.locator(byTestId('auto-pose'));
  if (!info.auto_pose.available) {
    assert.equal(await button.isDisabled(), true, 'Auto-pose disabled without the package');
    assert.match(await button.getAttribute('title'), /@mediapipe\/pose/);
    log(`SKIP auto-pose: ${info.auto_pose.message}`);
    return;
  }
  const keyed = new Set(JSON.parse(fs.readFileSync(keysPath, 'utf8')).keyframes.map((k) => k.frame));
  let frame = Math.floor(info.num_frames / 3);
  while (keyed.has(frame)) ++frame;
  await page.locator(byTestId('frame-number')).fill(String(frame));
  await page.locator(byTestId('frame-number')).press('Enter');
  await page.waitForFunction((f) => document.querySelector('#frame').src.endsWith(`/api/frame/${f}.jpg`), frame);
  await button.click();
  await page.waitForSelector(`${byTestId('auto-pose')}:is([data-state="done"], [data-state="none"], [data-state="failed"])`,
                             { timeout: 180000 });
  const note = await page.locator(byTestId('auto-pose-note')).textContent();
  assert.equal(await button.getAttribute('data-state'), 'done', `auto-pose: ${note}`);
  await page.waitForSelector(byTestId(`keyframe-${frame}`));
  const joints = await page.evaluate(async (f) => (await import('/js/main.js')).store.state.keyframes.get(f), frame);
  assert.deepEqual(Object.keys(joints).sort(), [...info.landmarks].sort(), 'all 20 landmarks filled');
  for (const [name, p] of Object.entries(joints)) {
    assert.ok(p.every(Number.isFinite) && p[0] > -info.width && p[0] < 2 * info.width, `${name} ${p}`);
  }
  log(`auto-pose at frame ${frame}: ${note}`);
  await page.screenshot({ path: path.join(shots, 'editor_auto_pose.png') });
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'vmocap-e2e-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  viewport: { width: 1440, height: 900 },
  acceptDownloads: true,
});
const pageErrors = [];
try {
  const page = context.pages()[0] || (await context.newPage());
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  // The page must not reach anything but its own server.
  const origin = new URL(url).origin;
  const foreign = [];
  page.on('request', (r) => { if (!r.url().startsWith(origin) && !r.url().startsWith('data:')) foreign.push(r.url()); });

  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]', { timeout: 20000 });
  const info = await page.evaluate(() => fetch('/api/info').then((r) => r.json()));
  log(`video ${info.width}x${info.height}, ${info.num_frames} frames`);

  // The frame is shown at the video's resolution.
  const frameView = page.locator(byTestId('frame-view'));
  await page.waitForFunction((sel) => document.querySelector(sel).naturalWidth > 0, byTestId('frame-view'));
  const natural = await frameView.evaluate((img) => [img.naturalWidth, img.naturalHeight]);
  assert.deepEqual(natural, [info.width, info.height], 'frame served at the video resolution');

  // Step: three arrows, one shift+arrow (10), then back one with the left arrow: frame 12.
  await page.locator('body').click({ position: { x: 5, y: 60 } });
  for (let i = 0; i < 3; ++i) await page.keyboard.press('ArrowRight');
  await page.keyboard.press('Shift+ArrowRight');
  await page.keyboard.press('ArrowLeft');
  const target = Math.min(12, info.num_frames - 2);
  assert.equal(await page.locator(byTestId('scrubber')).inputValue(), String(target), 'keyboard stepping');
  // The frame-number box jumps too.
  await page.locator(byTestId('frame-number')).fill('3');
  await page.locator(byTestId('frame-number')).press('Enter');
  assert.equal(await page.locator(byTestId('scrubber')).inputValue(), '3');
  await page.locator(byTestId('frame-number')).fill(String(target));
  await page.locator(byTestId('frame-number')).press('Enter');
  await page.waitForFunction((f) => document.querySelector('#frame').src.endsWith(`/api/frame/${f}.jpg`), target);

  // Make the frame a keyframe: it starts from the current trajectory, here interpolated linearly between
  // the neighbouring keyframes of the keys file the server started with.
  const initial = fs.existsSync(keysPath) ? JSON.parse(fs.readFileSync(keysPath, 'utf8')).keyframes : [];
  const below = initial.filter((k) => k.frame < target).pop();
  const above = initial.find((k) => k.frame > target);
  let expectedStart = null;
  if (below && above && below.joints.l_wrist && above.joints.l_wrist) {
    const t = (target - below.frame) / (above.frame - below.frame);
    expectedStart = below.joints.l_wrist.map((v, i) => v + t * (above.joints.l_wrist[i] - v));
  }
  await page.locator(byTestId('make-keyframe')).click();
  await page.waitForSelector(byTestId(`keyframe-${target}`));
  const handle = page.locator(byTestId('landmark-l_wrist'));
  await handle.waitFor({ state: 'visible' });
  const readCircle = () => handle.evaluate((c) => [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))]);
  const before = await readCircle();
  if (expectedStart) {
    assert.ok(Math.hypot(expectedStart[0] - before[0], expectedStart[1] - before[1]) < 0.05,
              `keyframe starts from the interpolated trajectory: ${before} vs ${expectedStart}`);
  }

  // Drag the left wrist by (+40, -24) screen pixels.
  const box = await handle.boundingBox();
  const frameBox = await frameView.boundingBox();
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  for (let i = 1; i <= 8; ++i) await page.mouse.move(cx + (40 * i) / 8, cy - (24 * i) / 8);
  await page.mouse.up();
  const after = await readCircle();
  const scale = info.width / frameBox.width;  // image pixels per screen pixel
  assert.ok(Math.abs(after[0] - before[0] - 40 * scale) < 1.0, `dragged x: ${before} -> ${after}`);
  assert.ok(Math.abs(after[1] - before[1] + 24 * scale) < 1.0, `dragged y: ${before} -> ${after}`);
  assert.equal(await page.locator(byTestId('save-state')).getAttribute('data-state'), 'dirty');

  // Autosave keeps the unsaved work in a side file.
  const autosave = `${keysPath}.autosave`;
  for (let i = 0; i < 40 && !fs.existsSync(autosave); ++i) await page.waitForTimeout(100);
  assert.ok(fs.existsSync(autosave), 'autosave written');
  const autosaved = JSON.parse(fs.readFileSync(autosave, 'utf8'));
  assert.ok(autosaved.keyframes.some((k) => k.frame === target), 'autosave holds the new keyframe');

  await page.screenshot({ path: path.join(shots, 'editor.png') });

  // Swap L/R arms exchanges the keyframe's elbows, wrists and hand tips and nothing else; twice, back.
  const circles = () => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#overlay circle[data-testid^="landmark-"]')]
    .map((c) => [c.dataset.testid.slice('landmark-'.length), [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))]])));
  const unswapped = await circles();
  assert.equal(await page.locator(byTestId('swap-arms')).isDisabled(), false, 'swap enabled at a keyframe');
  await page.locator(byTestId('swap-arms')).click();
  const swapped = await circles();
  for (const [name, p] of Object.entries(unswapped)) {
    const arm = /^[lr]_(elbow|wrist|hand_tip)$/.test(name);
    const other = arm ? (name[0] === 'l' ? 'r' : 'l') + name.slice(1) : name;
    assert.deepEqual(swapped[other], p, `${name} after Swap L/R arms`);
  }
  await page.locator(byTestId('swap-arms')).click();
  assert.deepEqual(await circles(), unswapped, 'swapped back');

  // Save: keys.json on disk has the keyframe with the dragged wrist; the previous file is kept as .bak.
  const hadFile = fs.existsSync(keysPath);
  await page.locator(byTestId('save')).click();
  await page.waitForSelector(`${byTestId('save-state')}[data-state="saved"]`);
  const keys = JSON.parse(fs.readFileSync(keysPath, 'utf8'));
  const key = keys.keyframes.find((k) => k.frame === target);
  assert.ok(key, 'keyframe saved');
  assert.ok(Math.abs(key.joints.l_wrist[0] - after[0]) < 0.01 && Math.abs(key.joints.l_wrist[1] - after[1]) < 0.01,
            `saved wrist ${key.joints.l_wrist} vs ${after}`);
  if (hadFile) assert.ok(fs.existsSync(`${keysPath}.bak`), '.bak kept');
  assert.deepEqual(keys.camera_tilt, {pitch_deg: 3, roll_deg: 0}, 'the camera tilt kept (run_e2e.sh sets it)');
  assert.ok(!fs.existsSync(autosave), 'autosave removed after saving');
  log(`saved ${keys.keyframes.length} keyframes; wrist at ${key.joints.l_wrist.map((v) => v.toFixed(1))}`);

  // The Floor panel shows keys.json's camera tilt and changes it; Save writes the new one, and unset it
  // leaves keys.json without one (Track then finds it from the feet).
  assert.equal(await page.locator(byTestId('tilt-given')).isChecked(), true, 'the tilt is given');
  assert.equal(await page.locator(byTestId('tilt-pitch')).inputValue(), '3.0');
  await page.locator(byTestId('tilt-pitch')).fill('4.5');
  await page.locator(byTestId('tilt-pitch')).dispatchEvent('change');
  await page.waitForSelector(`${byTestId('save-state')}[data-state="dirty"]`);
  await page.locator(byTestId('save')).click();
  await page.waitForSelector(`${byTestId('save-state')}[data-state="saved"]`);
  assert.deepEqual(JSON.parse(fs.readFileSync(keysPath, 'utf8')).camera_tilt, {pitch_deg: 4.5, roll_deg: 0}, 'tilt saved');
  await page.locator(byTestId('tilt-given')).uncheck();
  assert.equal(await page.locator(byTestId('tilt-pitch')).isDisabled(), true, 'the found tilt is read-only');
  await page.locator(byTestId('save')).click();
  await page.waitForSelector(`${byTestId('save-state')}[data-state="saved"]`);
  assert.equal('camera_tilt' in JSON.parse(fs.readFileSync(keysPath, 'utf8')), false, 'tilt unset');
  await page.locator(byTestId('tilt-given')).check();
  await page.locator(byTestId('save')).click();
  await page.waitForSelector(`${byTestId('save-state')}[data-state="saved"]`);
  log(`floor panel: camera_tilt ${JSON.stringify(JSON.parse(fs.readFileSync(keysPath, 'utf8')).camera_tilt)}`);

  // A frame step redraws the overlay and the frame's readouts and rebuilds no panel: the panels' nodes
  // survive it (only the "current" highlight moves) and the store's render counts show which views ran.
  const renders = () => page.evaluate(async () => Object.fromEntries((await import('/js/main.js')).store.renders));
  const panelNodes = '#keyframe-list li, #key-ticks .key-tick, #landmark-list label, #part-list label, #suggest button';
  const marked = await page.evaluate((sel) => {
    const nodes = [...document.querySelectorAll(sel)];
    for (const n of nodes) n.e2eMark = true;
    for (const n of document.querySelectorAll('#overlay circle')) n.e2eMark = true;
    return nodes.length;
  }, panelNodes);
  assert.ok(marked > info.landmarks.length + info.parts.length, `panel nodes: ${marked}`);
  const countsBefore = await renders();
  await page.locator('body').click({ position: { x: 5, y: 60 } });
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.locator(byTestId('scrubber')).inputValue(), String(target + 1));
  const countsAfter = await renders();
  const ran = Object.keys(countsAfter).filter((v) => countsAfter[v] !== countsBefore[v]).sort();
  assert.deepEqual(ran, ['depth-panel', 'frame-kind', 'frame-panel', 'keyframe-list', 'landmark-list', 'overlay', 'strip',
                        'transport', 'view3d'],
                   'views redrawn by a frame step');
  assert.ok(ran.every((v) => countsAfter[v] === countsBefore[v] + 1), 'each once');
  const kept = await page.evaluate((sel) => ({
    panels: [...document.querySelectorAll(sel)].filter((n) => !n.e2eMark).length,
    overlayRedrawn: [...document.querySelectorAll('#overlay circle')].every((n) => !n.e2eMark),
    currentKey: document.querySelector(`[data-testid="keyframe-${document.querySelector('#scrubber').value - 1}"]`).classList.contains('current'),
  }), panelNodes);
  assert.deepEqual(kept, { panels: 0, overlayRedrawn: true, currentKey: false }, 'panel nodes kept, overlay redrawn');
  await page.keyboard.press('ArrowLeft');
  assert.ok(await page.locator(byTestId(`keyframe-${target}`)).evaluate((li) => li.classList.contains('current')),
            'the current keyframe highlighted again');
  assert.equal(await page.locator(byTestId('frame-kind')).textContent(), 'keyframe');

  if (withTrack) {
    await page.locator(byTestId('track')).click();
    const progress = page.locator(byTestId('progress'));
    await page.waitForSelector(`${byTestId('progress')}[data-state="running"], ${byTestId('progress')}[data-state="done"]`);
    await page.waitForSelector(`${byTestId('progress')}:is([data-state="done"], [data-state="failed"])`, { timeout: 240000 });
    const stateNow = await progress.getAttribute('data-state');
    const stage = await page.locator('#track-stage').textContent();
    assert.equal(stateNow, 'done', `tracking ended: ${stage}`);
    assert.equal(await progress.getAttribute('aria-valuenow'), '100');
    await page.waitForSelector(`${byTestId('residual-strip')}[data-state="ready"]`);
    // Between the keyframes the tracked result is drawn over the video.
    const middle = Math.round((target + info.num_frames - 1) / 2);
    await page.locator(byTestId('frame-number')).fill(String(middle));
    await page.locator(byTestId('frame-number')).press('Enter');
    const overlay = page.locator(byTestId('result-overlay'));
    assert.equal(await overlay.getAttribute('display'), null, 'result overlay shown');
    assert.ok((await overlay.locator('line').count()) >= 15, 'result skeleton drawn');
    const strip = await page.locator(byTestId('residual-strip')).getAttribute('data-frames');
    assert.ok(Number(strip) > 0, 'residual strip has frames');
    log(`tracked: ${stage}; strip ${strip} frames; suggested ${await page.locator(byTestId('residual-strip')).getAttribute('data-suggested')}`);
    await page.waitForTimeout(300);
    await page.screenshot({ path: path.join(shots, 'editor_tracked.png') });
    // The exports download.
    const [download] = await Promise.all([page.waitForEvent('download'), page.locator(byTestId('export-result')).click()]);
    const exported = JSON.parse(fs.readFileSync(await download.path(), 'utf8'));
    assert.ok(exported.frames.length > 0, 'result.json exported');

    await depthButtonFlipsTheSide(page, info);
  }

  await autoPoseFillsTheFrame(page, info);

  assert.deepEqual(foreign, [], 'no requests outside the editor server');
  assert.deepEqual(pageErrors, [], 'no errors in the page');
  log('passed');
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
