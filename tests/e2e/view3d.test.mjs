// The editor's 3D view (web/js/view3d.js) in headless chromium with WebGL (SwiftShader): run by
// run_e2e.sh after editor.test.mjs has tracked, on the same server. The view loads the run's glTF with
// three.js served by the editor (/vendor/three/, web/node_modules/three), shows the skinned mannequin
// with its 22 bones, and follows the video frame: the clip time is (frame - first frame) / fps and the
// picture changes as the frame does.
//   VMOCAP_EDIT_URL  the page;  VMOCAP_SHOTS  folder for screenshots
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const url = process.env.VMOCAP_EDIT_URL;
const shots = process.env.VMOCAP_SHOTS || os.tmpdir();
const log = (...a) => console.log('[view3d]', ...a);

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'vmocap-view3d-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-quic', '--no-first-run', '--enable-unsafe-swiftshader',
         '--use-angle=swiftshader', '--disable-background-networking', '--disable-component-update'],
  viewport: { width: 1440, height: 900 },
});
try {
  const page = context.pages()[0] || (await context.newPage());
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const origin = new URL(url).origin;
  const foreign = [];
  page.on('request', (r) => { if (!r.url().startsWith(origin) && !r.url().startsWith('data:')) foreign.push(r.url()); });
  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]', { state: 'attached', timeout: 20000 });
  const view = page.locator('[data-testid="view3d"]');
  await page.waitForFunction(() => ['ready', 'failed'].includes(document.querySelector('#view3d').dataset.state),
                             null, { timeout: 30000 });
  const state = await view.evaluate((e) => ({ state: e.dataset.state, bones: e.dataset.bones, text: e.textContent }));
  assert.equal(state.state, 'ready', `the 3D view loads (${state.text})`);
  assert.equal(state.bones, '22', 'a skinned mannequin with 22 bones');
  const box = await view.boundingBox();
  assert.ok(box.width > 200 && box.height > 200, `the view has room beside the video (${box.width}x${box.height})`);
  const frameBox = await page.locator('#frame-box').boundingBox();
  assert.ok(frameBox.x + frameBox.width <= box.x + 1, 'the video and the 3D view side by side');

  // Scrub: the clip time follows the frame, and the picture changes with it.
  const info = await page.evaluate(() => fetch('/api/info').then((r) => r.json()));
  const glb = await page.evaluate(() => fetch('/api/export/motion.glb').then((r) => r.arrayBuffer()).then((b) => b.byteLength));
  assert.ok(glb > 1000, 'the glTF download');
  const result = await page.evaluate(() => fetch('/api/result').then((r) => r.json()));
  const frames = result.result.frames.map((f) => f.frame);
  const first = frames[0], last = frames[frames.length - 1];
  const pictures = [];
  for (const frame of [first, Math.round((first + last) / 2), last]) {
    await page.locator('[data-testid="frame-number"]').fill(String(frame));
    await page.locator('[data-testid="frame-number"]').press('Enter');
    await page.waitForFunction((f) => document.querySelector('#view3d').dataset.frame === String(f), frame);
    const time = Number(await view.getAttribute('data-time'));
    assert.ok(Math.abs(time - (frame - first) / info.fps) < 1e-3, `frame ${frame} at clip time ${time}`);
    const shot = path.join(shots, `view3d_${frame}.png`);
    pictures.push(await view.screenshot({ path: shot }));
  }
  assert.ok(!pictures[0].equals(pictures[1]) && !pictures[1].equals(pictures[2]), 'the mannequin moves with the frame');
  await page.screenshot({ path: path.join(shots, 'editor_3d.png') });

  // Unticking "3D view" hides it and gives the video the width back.
  await page.locator('[data-testid="show-3d"]').uncheck();
  assert.ok(await view.evaluate((e) => e.classList.contains('hidden')), 'the toggle hides the view');
  assert.deepEqual(foreign, [], 'the page reaches only its own server');
  assert.deepEqual(errors, [], 'no page errors');
  log('passed');
} finally {
  await context.close();
}
