// geomocap's clip viewer: plays a glTF/GLB (our clips: a skinned capsule body on the rig's
// skeleton, metres, Y up, facing +Z) or a BVH clip (three.js's BVHLoader) with a timeline, the
// skeleton, a ground grid and the axes, the camera framed on the whole clip's bounds.
// The source of viewer.bundle.js (build.mjs bundles it with three.js into one classic script, so
// that index.html also works opened as a file). The clip comes from ?file=URL (geomocap view), a
// file picker or a drop; window.viewerState is a read-only snapshot for tests.

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

// A plain background the browser test tells the avatar's pixels from (tests/viewer).
const BACKGROUND = '#2b3038';
const CLIP_EXTENSIONS = ['.glb', '.gltf', '.bvh'];
const BOUNDS_SAMPLES = 120;      // poses sampled over the clip to frame the camera on
const PROBE_NAME = /(head|hand|wrist|foot|ankle)$/i;  // bones whose world positions viewerState reports

const $ = (id) => document.getElementById(id);
const ui = {
  stage: $('stage'), canvas: $('view'), drop: $('drop'), message: $('message'),
  name: $('name'), details: $('details'), frame: $('frame'), time: $('time'),
  file: $('file'), play: $('play'), scrub: $('scrub'), speed: $('speed'),
  skeleton: $('show-skeleton'), grid: $('show-grid'), axes: $('show-axes'), reframe: $('reframe'),
};

let renderer;
try {
  renderer = new THREE.WebGLRenderer({ canvas: ui.canvas, antialias: true });
} catch (err) {
  showMessage(`WebGL is not available in this browser: ${err.message}`);
  throw err;
}
renderer.setPixelRatio(window.devicePixelRatio);
const scene = new THREE.Scene();
scene.background = new THREE.Color(BACKGROUND);
const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
const controls = new OrbitControls(camera, ui.canvas);
controls.enableDamping = false;
scene.add(new THREE.HemisphereLight(0xffffff, 0x5a5248, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 2.2);
scene.add(sun);
scene.add(sun.target);

// Helpers that depend on the clip's size; rebuilt for every clip.
const helpers = { grid: null, axes: null };

// The up-axis indicator: the world axes, labelled, turning with the camera in a corner of the
// view (a scene of their own, drawn over the clip's).
const GIZMO_SIZE = 130;  // CSS pixels
const gizmo = { scene: new THREE.Scene(), camera: new THREE.OrthographicCamera(-1.45, 1.45, 1.45, -1.45, 0.1, 10) };
function axisLabel(text, color) {
  const canvas = document.createElement('canvas');
  canvas.width = 128;
  canvas.height = 64;
  const context = canvas.getContext('2d');
  context.font = 'bold 40px system-ui, sans-serif';
  context.textAlign = 'center';
  context.textBaseline = 'middle';
  context.fillStyle = color;
  context.fillText(text, 64, 34);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
  sprite.scale.set(1.1, 0.55, 1);
  return sprite;
}
for (const [direction, color, text] of [[[1, 0, 0], '#ff5f5f', 'X'], [[0, 1, 0], '#4cd964', 'Y up'], [[0, 0, 1], '#5f9bff', 'Z']]) {
  const axis = new THREE.Vector3(...direction);
  gizmo.scene.add(new THREE.ArrowHelper(axis, new THREE.Vector3(), 0.9, color, 0.3, 0.16));
  const label = axisLabel(text, color);
  label.position.copy(axis).multiplyScalar(1.2);
  gizmo.scene.add(label);
}

// The clip on show.
let clip = null;  // { name, format, root, mixer, duration, fps, frames, skeletonHelper, bones, probes, bounds, groundY }
let time = 0;     // seconds into the clip
let playing = true;
let scrubbing = false;
let status = { loaded: false, error: null };
// Frames are drawn only when something changed: a paused clip costs nothing.
let dirty = true;
const invalidate = () => { dirty = true; };

function showMessage(text) {
  ui.message.textContent = text;
  ui.message.hidden = !text;
}

function fail(what, err) {
  const text = `${what}: ${err?.message ?? err}`;
  console.error(`geomocap viewer: ${text}`);
  status = { loaded: false, error: text };
  showMessage(text);
}

function extensionOf(name) {
  const dot = name.lastIndexOf('.');
  return dot < 0 ? '' : name.slice(dot).toLowerCase();
}

function baseName(url) {
  const path = url.split(/[?#]/)[0];
  const last = path.slice(path.lastIndexOf('/') + 1);
  try {
    return decodeURIComponent(last);
  } catch {
    return last;
  }
}

// ---- Loading -------------------------------------------------------------------------------

// `resources` maps the names of files picked or dropped beside a .gltf (its .bin, textures) to
// blob URLs, so that its relative URIs resolve without a server.
function makeManager(resources) {
  const manager = new THREE.LoadingManager();
  if (resources) {
    manager.setURLModifier((url) => resources.get(baseName(url)) ?? url);
  }
  return manager;
}

async function loadFromUrl(url) {
  const name = baseName(url);
  try {
    const format = extensionOf(name);
    if (format === '.bvh') {
      const text = await new THREE.FileLoader().loadAsync(url);
      show(name, format, fromBvh(text));
    } else {
      show(name, format, fromGltf(await new GLTFLoader().loadAsync(url)));
    }
  } catch (err) {
    fail(`cannot show ${name}`, err);
  }
}

async function loadFromFiles(fileList) {
  const files = [...fileList];
  const main = files.find((f) => CLIP_EXTENSIONS.includes(extensionOf(f.name)));
  if (!main) {
    fail('cannot show the files', `none of ${files.map((f) => f.name).join(', ')} is a .glb, .gltf or .bvh`);
    return;
  }
  const resources = new Map(files.filter((f) => f !== main).map((f) => [f.name, URL.createObjectURL(f)]));
  try {
    const format = extensionOf(main.name);
    if (format === '.bvh') {
      show(main.name, format, fromBvh(await main.text()));
    } else {
      const loader = new GLTFLoader(makeManager(resources));
      const gltf = await loader.parseAsync(await main.arrayBuffer(), '');
      show(main.name, format, fromGltf(gltf));
    }
  } catch (err) {
    fail(`cannot show ${main.name}`, err);
  } finally {
    for (const url of resources.values()) URL.revokeObjectURL(url);
  }
}

function fromGltf(gltf) {
  const root = gltf.scene;
  root.traverse((object) => {
    // A skinned mesh's bounds are those of its first pose: a clip that walks would be culled.
    if (object.isSkinnedMesh) object.frustumCulled = false;
  });
  const animation = gltf.animations.reduce((a, b) => (b.duration > (a?.duration ?? -1) ? b : a), null);
  return { root, animation };
}

// The joints whose CHANNELS include positions, from a BVH's HIERARCHY.
function jointsWithPositions(text) {
  const joints = new Set();
  let joint = null;
  for (const line of text.split('\n')) {
    const words = line.trim().split(/\s+/);
    if (words[0] === 'ROOT' || words[0] === 'JOINT') joint = words[1];
    else if (words[0] === 'CHANNELS' && words.some((w) => /position$/i.test(w))) joints.add(joint);
    else if (words[0] === 'MOTION') break;
  }
  return joints;
}

// A BVH is a bare skeleton: each bone gets a stick to each child and a ball, so that the motion
// reads as a figure and not only as SkeletonHelper's hairlines.
// Position channels are the joint's whole translation from its parent, as Blender's and
// assimp's importers read them; BVHLoader adds the joint's OFFSET to them, which lifts a file
// whose root OFFSET is the hip height (ours) off the floor by that height, so it is taken away.
function fromBvh(text) {
  const { skeleton, clip: animation } = new BVHLoader().parse(text);
  const positioned = jointsWithPositions(text);
  for (const track of animation.tracks) {
    const name = track.name.slice(0, -'.position'.length);
    if (!track.name.endsWith('.position') || !positioned.has(name)) continue;
    const offset = skeleton.getBoneByName(name)?.position;
    if (!offset) continue;
    for (let i = 0; i < track.values.length; i += 3) {
      track.values[i] -= offset.x;
      track.values[i + 1] -= offset.y;
      track.values[i + 2] -= offset.z;
    }
  }
  const root = new THREE.Group();
  root.add(skeleton.bones[0]);
  root.updateMatrixWorld(true);
  const rest = new THREE.Box3();
  for (const bone of skeleton.bones) rest.expandByPoint(bone.getWorldPosition(new THREE.Vector3()));
  const size = Math.max(rest.getSize(new THREE.Vector3()).length(), 1e-3);
  const radius = size * 0.012;
  const material = new THREE.MeshStandardMaterial({ color: 0xd9a066, roughness: 0.6 });
  const ball = new THREE.SphereGeometry(radius * 1.6, 12, 8);
  const up = new THREE.Vector3(0, 1, 0);
  for (const bone of skeleton.bones) {
    bone.add(new THREE.Mesh(ball, material));
    for (const child of bone.children) {
      if (!child.isBone) continue;
      const length = child.position.length();
      if (length < 1e-6) continue;
      const stick = new THREE.CylinderGeometry(radius, radius, length, 10);
      stick.translate(0, length / 2, 0);
      const mesh = new THREE.Mesh(stick, material);
      mesh.quaternion.setFromUnitVectors(up, child.position.clone().normalize());
      bone.add(mesh);
    }
  }
  return { root, animation };
}

// ---- The clip on show ----------------------------------------------------------------------

function disposeClip() {
  if (!clip) return;
  scene.remove(clip.root);
  scene.remove(clip.skeletonHelper);
  clip.mixer?.stopAllAction();
  clip.root.traverse((object) => {
    object.geometry?.dispose();
    for (const material of [object.material].flat()) {
      if (!material) continue;
      for (const value of Object.values(material)) if (value?.isTexture) value.dispose();
      material.dispose();
    }
  });
  clip.skeletonHelper.dispose();
  clip = null;
}

// Frame rate and frame count from the keys: the shortest step between two keys of any track
// (a reduced glTF has fewer keys on some tracks, never a finer step than the frames').
function frameTiming(animation) {
  if (!animation || !(animation.duration > 0)) return { fps: 0, frames: 1 };
  let step = Infinity;
  for (const track of animation.tracks) {
    for (let i = 1; i < track.times.length; i++) step = Math.min(step, track.times[i] - track.times[i - 1]);
  }
  if (!Number.isFinite(step) || step <= 0) return { fps: 0, frames: 1 };
  const fps = 1 / step;
  return { fps, frames: Math.round(animation.duration * fps) + 1 };
}

function show(name, format, { root, animation }) {
  disposeClip();
  scene.add(root);
  const mixer = new THREE.AnimationMixer(root);
  if (animation) mixer.clipAction(animation).play();
  const skeletonHelper = new THREE.SkeletonHelper(root);
  skeletonHelper.visible = ui.skeleton.checked;
  scene.add(skeletonHelper);
  const bones = [];
  root.traverse((object) => {
    if (object.isBone) bones.push(object);
  });
  const probes = bones.filter((b) => PROBE_NAME.test(b.name));
  clip = {
    name, format: format.slice(1), root, mixer, skeletonHelper, bones, probes,
    duration: animation?.duration ?? 0, ...frameTiming(animation),
  };
  clip.bounds = clipBounds();
  // The floor is y = 0 (our clips stand on it), unless the whole clip is below it.
  clip.groundY = clip.bounds.max.y <= 0 ? clip.bounds.min.y : 0;
  buildHelpers();
  frameCamera();
  ui.scrub.max = String(clip.duration);
  ui.scrub.step = clip.fps > 0 ? String(1 / clip.fps) : 'any';
  ui.scrub.disabled = !(clip.duration > 0);
  ui.drop.hidden = true;
  ui.name.textContent = name;
  ui.details.textContent = `${clip.format.toUpperCase()} · ${bones.length} bones` +
    (clip.fps > 0 ? ` · ${clip.frames} frames at ${formatNumber(clip.fps)} fps` : ' · no animation');
  document.title = `${name} · geomocap viewer`;
  showMessage('');
  time = 0;
  setPlaying(clip.duration > 0);
  applyTime();
  status = { loaded: true, error: null };
}

// Sets every track to `time`. LoopRepeat would wrap the very end back to the first pose, so the
// last instant is held just short of it.
function applyTime() {
  if (!clip) return;
  if (clip.duration > 0) clip.mixer.setTime(Math.min(time, clip.duration * (1 - 1e-7)));
  clip.root.updateMatrixWorld(true);
  invalidate();
}

// The box around every pose of the clip (skinned vertices and bones alike).
function clipBounds() {
  const box = new THREE.Box3();
  const samples = clip.duration > 0 ? Math.min(BOUNDS_SAMPLES, clip.frames) : 1;
  const point = new THREE.Vector3();
  for (let i = 0; i < samples; i++) {
    time = samples > 1 ? (clip.duration * i) / (samples - 1) : 0;
    applyTime();
    box.expandByObject(clip.root, true);
    for (const bone of clip.bones) box.expandByPoint(bone.getWorldPosition(point));
  }
  if (box.isEmpty()) box.setFromCenterAndSize(new THREE.Vector3(0, 0.5, 0), new THREE.Vector3(1, 1, 1));
  return box;
}

function niceStep(length) {
  const power = 10 ** Math.floor(Math.log10(length));
  const m = length / power;
  return (m < 2 ? 1 : m < 5 ? 2 : 5) * power;
}

function buildHelpers() {
  if (helpers.grid) {
    scene.remove(helpers.grid);
    helpers.grid.dispose();
  }
  if (helpers.axes) {
    scene.remove(helpers.axes);
    helpers.axes.dispose();
  }

  const size = clip.bounds.getSize(new THREE.Vector3());
  const center = clip.bounds.getCenter(new THREE.Vector3());
  const height = Math.max(size.y, 1e-3);
  const extent = Math.max(size.x, size.z, height) * 2.5;
  const cell = niceStep(extent / 10);
  const divisions = Math.ceil(extent / cell / 2) * 2;
  helpers.grid = new THREE.GridHelper(divisions * cell, divisions, 0x8a93a3, 0x4a505c);
  helpers.grid.position.set(Math.round(center.x / cell) * cell, clip.groundY, Math.round(center.z / cell) * cell);
  helpers.grid.visible = ui.grid.checked;
  scene.add(helpers.grid);

  // The world axes at the origin on the floor: X red, Y green, Z blue.
  helpers.axes = new THREE.AxesHelper(height * 0.25);
  helpers.axes.position.set(0, clip.groundY, 0);
  helpers.axes.material.depthTest = false;
  helpers.axes.renderOrder = 1;
  helpers.axes.visible = ui.axes.checked;
  scene.add(helpers.axes);
}

// Looks at the clip's box from the front (+Z, where our subjects face), a little above and to
// the side, from as far as fits the whole box.
function frameCamera() {
  if (!clip) return;
  const size = clip.bounds.getSize(new THREE.Vector3());
  const center = clip.bounds.getCenter(new THREE.Vector3());
  const tan = Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
  const radius = Math.max(size.length() / 2, 1e-3);
  const distance = Math.max(size.y / 2 / tan, Math.max(size.x, size.z) / 2 / (tan * camera.aspect)) * 1.2 + Math.max(size.x, size.z) / 2;
  const direction = new THREE.Vector3(0.35, 0.25, 1).normalize();
  camera.position.copy(center).addScaledVector(direction, distance);
  camera.near = Math.max(distance / 100, radius / 1000);
  camera.far = distance * 100 + radius * 10;
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
  invalidate();
  sun.position.copy(center).add(new THREE.Vector3(radius * 2, radius * 4, radius * 3));
  sun.target.position.copy(center);
}

// ---- Controls ------------------------------------------------------------------------------

function formatNumber(x) {
  return Number.isInteger(x) ? String(x) : x.toFixed(2).replace(/\.?0+$/, '');
}

function currentFrame() {
  if (!clip || !(clip.fps > 0)) return 0;
  return Math.min(clip.frames - 1, Math.max(0, Math.round(time * clip.fps)));
}

function setPlaying(value) {
  playing = value && clip !== null && clip.duration > 0;
  ui.play.textContent = playing ? 'Pause' : 'Play';
  ui.play.setAttribute('aria-pressed', String(playing));
}

function seek(seconds) {
  if (!clip) return;
  time = Math.min(Math.max(seconds, 0), clip.duration);
  applyTime();
}

controls.addEventListener('change', invalidate);
document.addEventListener('input', invalidate);
document.addEventListener('change', invalidate);
ui.play.addEventListener('click', () => setPlaying(!playing));
ui.scrub.addEventListener('pointerdown', () => { scrubbing = true; });
window.addEventListener('pointerup', () => { scrubbing = false; });
ui.scrub.addEventListener('input', () => seek(Number(ui.scrub.value)));
ui.skeleton.addEventListener('change', () => { if (clip) clip.skeletonHelper.visible = ui.skeleton.checked; });
ui.grid.addEventListener('change', () => { if (helpers.grid) helpers.grid.visible = ui.grid.checked; });
ui.axes.addEventListener('change', () => { if (helpers.axes) helpers.axes.visible = ui.axes.checked; });
ui.reframe.addEventListener('click', frameCamera);
ui.file.addEventListener('change', () => {
  if (ui.file.files.length > 0) loadFromFiles(ui.file.files);
});
// Keys a focused control handles itself: a select's arrows, a button's or a checkbox's Space,
// the slider's arrows (a frame: its step).
function keyForTheControl(event) {
  const target = event.target;
  if (target instanceof HTMLSelectElement) return true;
  if (target instanceof HTMLButtonElement || (target instanceof HTMLInputElement && target.type === 'checkbox')) return event.key === ' ';
  if (target instanceof HTMLInputElement && target.type === 'range') return event.key !== ' ';
  return target instanceof HTMLInputElement;
}
window.addEventListener('keydown', (event) => {
  if (!clip || !(clip.fps > 0) || keyForTheControl(event)) return;
  if (event.key === ' ') {
    setPlaying(!playing);
  } else if (event.key === 'ArrowRight' || event.key === 'ArrowLeft') {
    setPlaying(false);
    seek((currentFrame() + (event.key === 'ArrowRight' ? 1 : -1)) / clip.fps);
  } else {
    return;
  }
  event.preventDefault();
});
window.addEventListener('dragover', (event) => {
  event.preventDefault();
  ui.stage.classList.add('dragging');
});
window.addEventListener('dragleave', () => ui.stage.classList.remove('dragging'));
window.addEventListener('drop', (event) => {
  event.preventDefault();
  ui.stage.classList.remove('dragging');
  if (event.dataTransfer?.files.length > 0) loadFromFiles(event.dataTransfer.files);
});

// ---- The loop ------------------------------------------------------------------------------

function resize() {
  const width = Math.max(1, ui.stage.clientWidth);
  const height = Math.max(1, ui.stage.clientHeight);
  renderer.setSize(width, height, false);
  camera.aspect = width / height;
  camera.updateProjectionMatrix();
  invalidate();
}
new ResizeObserver(resize).observe(ui.stage);
resize();

// The gizmo looks at the axes from the main camera's direction, in the view's bottom left corner.
function renderGizmo() {
  if (!ui.axes.checked) return;
  gizmo.camera.position.copy(camera.position).sub(controls.target).setLength(5);
  gizmo.camera.quaternion.copy(camera.quaternion);
  const size = Math.min(GIZMO_SIZE, ui.stage.clientWidth, ui.stage.clientHeight);
  renderer.autoClear = false;
  renderer.clearDepth();
  renderer.setViewport(8, 8, size, size);
  renderer.render(gizmo.scene, gizmo.camera);
  renderer.setViewport(0, 0, ui.stage.clientWidth, ui.stage.clientHeight);
  renderer.autoClear = true;
}

function setText(element, text) {
  if (element.textContent !== text) element.textContent = text;
}

function updateReadout() {
  if (!clip) return;
  if (!scrubbing && Number(ui.scrub.value) !== time) ui.scrub.value = String(time);
  setText(ui.frame, clip.fps > 0 ? `frame ${currentFrame() + 1} / ${clip.frames}` : '');
  setText(ui.time, `${time.toFixed(2)} s / ${clip.duration.toFixed(2)} s`);
}

let last = performance.now();
function tick(now) {
  const dt = Math.min((now - last) / 1000, 0.1);  // a background tab does not jump the clip
  last = now;
  if (clip && playing && !scrubbing) {
    time = (time + dt * Number(ui.speed.value)) % clip.duration;
    applyTime();
  }
  controls.update();
  if (dirty) {
    dirty = false;
    renderer.render(scene, camera);
    renderGizmo();
  }
  updateReadout();
  requestAnimationFrame(tick);
}
requestAnimationFrame(tick);

// A read-only snapshot of what is on show, for tests and the console.
const vector = (v) => [v.x, v.y, v.z];
Object.defineProperty(window, 'viewerState', {
  enumerable: true,
  get() {
    const state = { ...status, background: BACKGROUND };
    if (clip) {
      const point = new THREE.Vector3();
      Object.assign(state, {
        file: clip.name, format: clip.format, time, duration: clip.duration, fps: clip.fps, frames: clip.frames,
        frame: currentFrame(), playing, speed: Number(ui.speed.value), bones: clip.bones.length,
        bounds: { min: vector(clip.bounds.min), max: vector(clip.bounds.max) }, groundY: clip.groundY,
        probes: Object.fromEntries(clip.probes.map((b) => [b.name, vector(b.getWorldPosition(point))])),
      });
    }
    return Object.freeze(state);
  },
});

const requested = new URLSearchParams(window.location.search).get('file');
if (requested) {
  ui.drop.hidden = true;
  loadFromUrl(requested);
}
