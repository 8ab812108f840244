// three.js's GLTFLoader reads vmocap's .glb in Debian's headless chromium (run by run_gltf_e2e.sh):
// a skinned mesh with a bone per joint, the animation's duration and tracks, the bones at vmocap's joint
// positions and each part's skinned vertices around its posed segment at the fixture's frames.
//   VMOCAP_GLB           the .glb (bvh_blender_fixture's)
//   VMOCAP_GLB_EXPECTED  its expected joints (check_gltf.py's format: glTF axes, metres)
//   VMOCAP_SHOTS         optional folder for a screenshot of the mannequin (when WebGL is available)
import assert from 'node:assert/strict';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const glbPath = process.env.VMOCAP_GLB;
const expected = JSON.parse(fs.readFileSync(process.env.VMOCAP_GLB_EXPECTED, 'utf8'));
const log = (...a) => console.log('[gltf-e2e]', ...a);

// The page: three.js from this folder's npm copy through an import map, the .glb beside it.
const page = `<!doctype html><html><body style="margin:0">
<script type="importmap">{"imports": {"three": "/three/build/three.module.js",
  "three/addons/": "/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
window.libs = { THREE, GLTFLoader };
document.body.dataset.ready = 'true';
</script></body></html>`;
const threeRoot = path.join(here, 'node_modules', 'three');
const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://localhost');
  let file = null;
  if (url.pathname === '/') {
    res.writeHead(200, { 'Content-Type': 'text/html' });
    res.end(page);
    return;
  }
  if (url.pathname === '/fixture.glb') file = glbPath;
  if (url.pathname.startsWith('/three/')) {
    file = path.join(threeRoot, path.normalize(url.pathname.slice('/three/'.length)));
    if (!file.startsWith(threeRoot)) file = null;
  }
  if (!file || !fs.existsSync(file)) {
    res.writeHead(404);
    res.end();
    return;
  }
  const type = file.endsWith('.js') ? 'text/javascript' : 'application/octet-stream';
  res.writeHead(200, { 'Content-Type': type });
  res.end(fs.readFileSync(file));
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const origin = `http://127.0.0.1:${server.address().port}`;

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'vmocap-gltf-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-quic', '--no-first-run', '--enable-unsafe-swiftshader',
         '--use-angle=swiftshader', '--disable-background-networking', '--disable-component-update'],
  viewport: { width: 480, height: 640 },
});
try {
  const tab = context.pages()[0] || (await context.newPage());
  const errors = [];
  tab.on('pageerror', (e) => errors.push(e.message));
  await tab.goto(origin);
  await tab.waitForSelector('body[data-ready="true"]', { state: 'attached', timeout: 20000 });
  const got = await tab.evaluate(async (expected) => {
    const { THREE, GLTFLoader } = window.libs;
    const gltf = await new GLTFLoader().loadAsync('/fixture.glb');
    const meshes = [];
    gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
    const mesh = meshes[0];
    const clip = gltf.animations[0];
    const mixer = new THREE.AnimationMixer(gltf.scene);
    mixer.clipAction(clip).play();
    let worstJoint = 0, worstJointAt = '', worstCentre = 0, worstCentreAt = '';
    const v = new THREE.Vector3();
    const skinIndex = mesh.geometry.getAttribute('skinIndex');
    for (const entry of expected.frames) {
      mixer.setTime(entry.frame / expected.fps);
      gltf.scene.updateMatrixWorld(true);
      for (const [name, p] of Object.entries(entry.joints)) {
        gltf.scene.getObjectByName(name).getWorldPosition(v);
        const d = v.distanceTo(new THREE.Vector3(...p));
        if (d > worstJoint) { worstJoint = d; worstJointAt = `${name} at frame ${entry.frame}`; }
      }
      // Each part's skinned vertices centre on its posed segment.
      const sums = {}, counts = {};
      for (let i = 0; i < skinIndex.count; ++i) {
        const name = mesh.skeleton.bones[skinIndex.getX(i)].name;
        mesh.getVertexPosition(i, v).applyMatrix4(mesh.matrixWorld);
        (sums[name] ||= new THREE.Vector3()).add(v);
        counts[name] = (counts[name] || 0) + 1;
      }
      for (const [name, [a, b]] of Object.entries(entry.segments)) {
        const middle = new THREE.Vector3(...a).add(new THREE.Vector3(...b)).multiplyScalar(0.5);
        const d = sums[name].divideScalar(counts[name]).distanceTo(middle);
        if (d > worstCentre) { worstCentre = d; worstCentreAt = `${name} at frame ${entry.frame}`; }
      }
    }
    // A picture when WebGL is there (not asserted: headless chromium may have none).
    let rendered = false;
    try {
      mixer.setTime(0);
      const renderer = new THREE.WebGLRenderer({ antialias: true });
      renderer.setSize(480, 640);
      document.body.appendChild(renderer.domElement);
      const scene = new THREE.Scene();
      scene.background = new THREE.Color(0xf0f0f0);
      scene.add(gltf.scene, new THREE.HemisphereLight(0xffffff, 0x606060, 2.5));
      const light = new THREE.DirectionalLight(0xffffff, 1.5);
      light.position.set(2, 4, 3);
      scene.add(light);
      const camera = new THREE.PerspectiveCamera(35, 480 / 640, 0.1, 20);
      camera.position.set(1.2, 1.1, 3.4);
      camera.lookAt(0, 0.9, 0);
      renderer.render(scene, camera);
      rendered = true;
    } catch (e) {
      rendered = String(e);
    }
    return {
      meshes: meshes.length, skinned: !!mesh.isSkinnedMesh, bones: mesh.skeleton?.bones.length,
      vertexColors: mesh.material.vertexColors, duration: clip.duration, tracks: clip.tracks.length,
      worstJoint, worstJointAt, worstCentre, worstCentreAt, rendered,
    };
  }, expected);
  log(JSON.stringify(got));
  assert.deepEqual(errors, [], 'no page errors');
  assert.equal(got.meshes, 1, 'one mesh');
  assert.ok(got.skinned, 'the mesh is a SkinnedMesh');
  assert.equal(got.bones, expected.bones.length, 'a bone per joint');
  assert.ok(got.vertexColors, 'vertex colours on');
  assert.ok(Math.abs(got.duration - (expected.num_frames - 1) / expected.fps) < 1e-5, 'duration');
  assert.equal(got.tracks, 18, '17 rotations and the root translation');
  assert.ok(got.worstJoint < 1e-4 * expected.height, `bones at the joints (worst ${got.worstJointAt})`);
  assert.ok(got.worstCentre < 0.02, `parts on their segments (worst ${got.worstCentreAt})`);
  if (got.rendered === true && process.env.VMOCAP_SHOTS) {
    fs.mkdirSync(process.env.VMOCAP_SHOTS, { recursive: true });
    await tab.locator('canvas').screenshot({ path: path.join(process.env.VMOCAP_SHOTS, 'gltf_threejs.png') });
  }
  log('passed');
} finally {
  await context.close();
  server.close();
}
