// The tracked result in 3D beside the video: the run's glTF (/api/export/motion.glb: the skinned
// mannequin on the level floor) drawn with three.js (web/node_modules/three, served by the editor under
// /vendor/three/ through index.html's import map), posed at the current video frame, so scrubbing moves
// it in step with the video. Drag to turn the view, scroll to zoom. Without three.js installed (npm ci in
// web/) the box says so and the rest of the editor is unaffected.
import {$} from './dom.js';
import {Topic} from './state.js';

const LOADER = '/vendor/three/examples/jsm/loaders/GLTFLoader.js';
const CONTROLS = '/vendor/three/examples/jsm/controls/OrbitControls.js';

// Returns the clip time (seconds) of video frame `frame` for a glTF whose time 0 is `firstFrame` at
// `fps`, held at the ends of the clip.
export function clipTime(frame, firstFrame, fps, duration) {
  return Math.min(Math.max((frame - firstFrame) / fps, 0), duration);
}

export function installView3d(store) {
  const box = $('view3d');
  const toggle = $('show-3d');
  const status = document.createElement('div');
  status.className = 'view3d-status';
  box.appendChild(status);
  let view = null;     // {THREE, renderer, scene, camera, controls, mixer, duration, firstFrame, fps}
  let loadedRun = 0;   // the result run the view shows
  let loading = null;  // the run being loaded

  const wanted = () => toggle.checked && store.state.result !== null;
  const setVisible = (on) => {
    if (box.classList.contains('hidden') !== on) return;
    box.classList.toggle('hidden', !on);
    window.dispatchEvent(new Event('resize'));  // the video's box takes the remaining width
  };
  const render = () => { if (view) view.renderer.render(view.scene, view.camera); };
  const resize = () => {
    if (!view || box.classList.contains('hidden')) return;
    const w = Math.max(1, box.clientWidth), h = Math.max(1, box.clientHeight);
    view.renderer.setSize(w, h, false);
    view.camera.aspect = w / h;
    view.camera.updateProjectionMatrix();
    render();
  };
  const pose = () => {
    if (!view) return;
    const t = clipTime(store.state.frame, view.firstFrame, view.fps, view.duration);
    view.mixer.setTime(t);
    box.dataset.time = t.toFixed(4);
    box.dataset.frame = String(store.state.frame);
    render();
  };

  function build(THREE, OrbitControls, gltf) {
    const renderer = new THREE.WebGLRenderer({antialias: true});
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0x1a1e24);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x404850, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, 5, 4);
    scene.add(sun, new THREE.GridHelper(10, 20, 0x5a6270, 0x30363f), gltf.scene);
    // The glTF's +Z points towards the video's camera: look from there, at the first frame's hips.
    const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 100);
    const mixer = new THREE.AnimationMixer(gltf.scene);
    const clip = gltf.animations[0];
    mixer.clipAction(clip).play();
    mixer.setTime(0);
    gltf.scene.updateMatrixWorld(true);
    const hips = gltf.scene.getObjectByName('Hips').getWorldPosition(new THREE.Vector3());
    camera.position.set(hips.x, 1.6, hips.z + 4.5);
    const controls = new OrbitControls(camera, renderer.domElement);
    controls.target.set(hips.x, 0.9, hips.z);
    controls.update();
    controls.addEventListener('change', render);
    const extras = gltf.scene.userData || {};
    box.appendChild(renderer.domElement);
    return {THREE, renderer, scene, camera, controls, mixer, duration: clip.duration,
            firstFrame: Number(extras.first_frame || 0), fps: Number(extras.fps || store.state.info.fps)};
  }

  async function load(run) {
    loading = run;
    status.textContent = 'Loading the 3D view…';
    box.dataset.state = 'loading';
    let modules;
    try {
      modules = await Promise.all([import('three'), import(LOADER), import(CONTROLS)]);
    } catch (e) {
      status.textContent = 'No 3D view: three.js is not installed (./vmocap.sh build runs npm ci in web/)';
      box.dataset.state = 'failed';
      loading = null;
      return;
    }
    const [THREE, {GLTFLoader}, {OrbitControls}] = modules;
    try {
      const gltf = await new GLTFLoader().loadAsync(`/api/export/motion.glb?run=${run}`);
      if (loading !== run) return;
      if (view) {
        view.renderer.domElement.remove();
        view.renderer.dispose();
      }
      view = build(THREE, OrbitControls, gltf);
      loadedRun = run;
      status.textContent = '';
      box.dataset.state = 'ready';
      box.dataset.bones = String(gltf.scene.getObjectByProperty('isSkinnedMesh', true)?.skeleton.bones.length || 0);
      resize();
      pose();
    } catch (e) {
      status.textContent = `No 3D view: ${e.message}`;
      box.dataset.state = 'failed';
    } finally {
      if (loading === run) loading = null;
    }
  }

  const update = (state, changed) => {
    $('export-glb').classList.toggle('disabled', state.result === null);
    setVisible(wanted());
    if (!wanted()) return;
    if (state.resultRun !== loadedRun && loading !== state.resultRun) load(state.resultRun);
    if (changed.has(Topic.LAYOUT)) resize();
    if (changed.has(Topic.FRAME) || changed.has(Topic.RESULT)) pose();
  };
  store.subscribe('view3d', [Topic.RESULT, Topic.FRAME, Topic.LAYOUT], update);
  toggle.addEventListener('change', () => update(store.state, new Set([Topic.LAYOUT])));
}
