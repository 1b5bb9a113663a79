// geomocap's live page: connects to `geomocap live`'s pose stream (docs/LIVE.md), loads the
// avatar the skeleton message names, and sets its bones from every pose message: each bone's
// local rotation, the root's position. A corner shows the front view's silhouette outline and
// labels; the header the frame rate, the latency (frame arrival at the server to the pose on
// this page) and the frames missed. window.liveState is a read-only snapshot for tests.
// The source of live.bundle.js (build.mjs bundles it with three.js).

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const PROTOCOL_VERSION = 1;
const BACKGROUND = '#2b3038';  // plain, so that a test tells the avatar's pixels from it
const LABEL_COLOURS = { head: '#ffd166', left_hand: '#06d6a0', right_hand: '#ef476f', left_foot: '#118ab2', right_foot: '#c77dff' };

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const state = {
  connected: false, closed: null, skeleton: false, avatarLoaded: false, error: null,
  source: null, bones: 0, messages: 0, poses: 0, frame: -1, seq: -1, missed: 0,
  fps: 0, latencyMs: null, serverLatencyMs: null,
  // Per pose applied: the largest distance between a bone's world position in the scene and the
  // one the message streamed (metres); the worst over all poses.
  lastError: null, worstError: 0,
  positions: null,  // the last pose's bone world positions in the scene, by bone name
  streamed: null,   // ... and as streamed
};
window.liveState = state;
function fail(text) {
  state.error = text;
  $('message').textContent = text;
  $('message').hidden = false;
}

const renderer = new THREE.WebGLRenderer({ canvas: $('view'), antialias: true });
renderer.setPixelRatio(window.devicePixelRatio);
const scene = new THREE.Scene();
scene.background = new THREE.Color(BACKGROUND);
const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
camera.position.set(1.6, 1.5, 4.6);
const controls = new OrbitControls(camera, $('view'));
controls.target.set(0, 0.9, 0);
controls.update();
scene.add(new THREE.HemisphereLight(0xffffff, 0x5a5248, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 2.2);
sun.position.set(2, 4, 3);
scene.add(sun);
const grid = new THREE.GridHelper(6, 12, 0x6b7280, 0x474d57);
grid.visible = params.get('grid') !== '0';
scene.add(grid);

let bones = [];        // skeleton message order: the avatar's Object3D per bone
let avatar = null;
let skeleton = null;   // the skeleton message
let pending = null;    // the newest pose not yet applied (poses can outrun the avatar's loading)
let socket = null;

function resize() {
  const canvas = $('view');
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.floor(w * devicePixelRatio) || canvas.height !== Math.floor(h * devicePixelRatio)) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
}

// An --avatar (message.avatar_bones not empty) is retargeted: each of its bones at a role of the
// bone maps turns in the world as our bone at that role turns from the rest pose, about the
// avatar's own rest (both rest poses alike: a T-pose), the motion turned toward the avatar's
// facing; its hips travel as ours, scaled by the hip heights.
let retarget = null;
function prepareRetarget(message) {
  const drive = [];
  for (const b of message.avatar_bones) {
    const node = avatar.getObjectByName(THREE.PropertyBinding.sanitizeNodeName(b.node));
    if (!node) return fail(`the avatar has no node named ${b.node} (role ${b.role})`);
    let depth = 0;
    for (let p = node.parent; p; p = p.parent) ++depth;
    drive.push({ ...b, node, depth });
  }
  drive.sort((a, b) => a.depth - b.depth);
  avatar.updateMatrixWorld(true);
  for (const d of drive) d.restWorld = d.node.getWorldQuaternion(new THREE.Quaternion());
  const hips = drive.find((d) => d.role === 'hips');
  if (!hips) return fail('the avatar has no hips in its bone map');
  const f = message.avatar_forward;
  const turn = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), Math.atan2(f[0], f[2]));
  const ourHips = new THREE.Vector3(...message.bones[hips.bone].offset);  // the root's rest position
  const avatarHips = hips.node.getWorldPosition(new THREE.Vector3());
  // Pairs of driven bones whose our bones are parent and child: their directions are compared.
  const byBone = new Map(drive.map((d) => [d.bone, d]));
  const pairs = drive.filter((d) => byBone.has(message.bones[d.bone].parent)).map((d) => [byBone.get(message.bones[d.bone].parent), d]);
  retarget = { drive, hips, turn, ourHips, avatarHips, scale: avatarHips.y / ourHips.y, pairs };
  state.retargeted = true;
  state.drivenBones = drive.map((d) => `${d.role}:${d.node.name}`);
}

function loadAvatar(message) {
  new GLTFLoader().load(message.avatar, (gltf) => {
    if (avatar) scene.remove(avatar);
    avatar = gltf.scene;
    if (message.avatar_bones.length > 0) {
      prepareRetarget(message);
      if (!retarget) return;
    } else {
      bones = message.bones.map((b) => avatar.getObjectByName(b.name) ?? null);
      const missing = message.bones.filter((b, i) => bones[i] === null).map((b) => b.name);
      if (missing.length > 0) return fail(`the avatar has no bones named ${missing.join(', ')}`);
    }
    scene.add(avatar);
    state.avatarLoaded = true;
    dirty = true;
    // Ready for poses: `geomocap live --wait-client` starts the input on a hello.
    if (socket?.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ version: PROTOCOL_VERSION, type: 'hello', client: 'geomocap live page' }));
    if (pending) applyPose(pending);
  }, undefined, (err) => fail(`cannot load the avatar ${message.avatar}: ${err.message ?? err}`));
}

function applyRetargeted(m) {
  const r = retarget;
  const world = [];  // our bones' world rotations (the rest pose identity)
  for (let j = 0; j < skeleton.bones.length; ++j) {
    const q = new THREE.Quaternion(...m.rotations[j]);
    const parent = skeleton.bones[j].parent;
    world.push(parent < 0 ? q : world[parent].clone().multiply(q));
  }
  const turnInverse = r.turn.clone().invert();
  const parentWorld = new THREE.Quaternion();
  for (const d of r.drive) {
    const target = r.turn.clone().multiply(world[d.bone]).multiply(turnInverse).multiply(d.restWorld);
    d.node.parent.updateWorldMatrix(true, false);
    d.node.parent.getWorldQuaternion(parentWorld);
    d.node.quaternion.copy(parentWorld.invert().multiply(target));
    if (d === r.hips) {
      const p = new THREE.Vector3(...m.root).sub(r.ourHips).multiplyScalar(r.scale).applyQuaternion(r.turn).add(r.avatarHips);
      d.node.position.copy(d.node.parent.worldToLocal(p));
    }
    d.node.updateMatrixWorld(true);
  }
  avatar.updateMatrixWorld(true);
  // Each driven pair's direction against ours, turned: the angle between them (radians).
  let worst = 0;
  const a = new THREE.Vector3(), b = new THREE.Vector3();
  for (const [parent, child] of r.pairs) {
    child.node.getWorldPosition(a).sub(parent.node.getWorldPosition(b));
    const ours = new THREE.Vector3(...m.positions[child.bone]).sub(new THREE.Vector3(...m.positions[parent.bone])).applyQuaternion(r.turn);
    if (a.lengthSq() > 1e-12 && ours.lengthSq() > 1e-12) worst = Math.max(worst, a.angleTo(ours));
  }
  state.lastAngle = worst;
  state.worstAngle = Math.max(state.worstAngle ?? 0, worst);
  follow(r.hips.node.getWorldPosition(a).toArray());
  ++state.poses;
  dirty = true;
}

function applyPose(m) {
  pending = m;
  if (!state.avatarLoaded || !m.rotations) return;
  if (retarget) return applyRetargeted(m);
  for (let i = 0; i < bones.length; ++i) {
    const q = m.rotations[i];
    bones[i].quaternion.set(q[0], q[1], q[2], q[3]);
  }
  bones[0].position.set(m.root[0], m.root[1], m.root[2]);
  avatar.updateMatrixWorld(true);
  follow(m.root);
  const p = new THREE.Vector3();
  let worst = 0;
  const positions = {}, streamed = {};
  for (let i = 0; i < bones.length; ++i) {
    bones[i].getWorldPosition(p);
    const s = m.positions[i];
    worst = Math.max(worst, Math.hypot(p.x - s[0], p.y - s[1], p.z - s[2]));
    positions[skeleton.bones[i].name] = [p.x, p.y, p.z];
    streamed[skeleton.bones[i].name] = s;
  }
  state.lastError = worst;
  state.worstError = Math.max(state.worstError, worst);
  dirty = true;
  state.positions = positions;
  state.streamed = streamed;
  ++state.poses;
}

// The camera keeps its offset from the subject (as the user last orbited it) and follows the
// hips over the floor, so that a person walking about stays in view.
function follow(root) {
  const offset = camera.position.clone().sub(controls.target);
  controls.target.set(root[0], controls.target.y, root[2]);
  camera.position.copy(controls.target).add(offset);
  controls.update();
}

// The corner: the silhouette's outline and the labels, in the front image's pixels scaled in.
function drawCorner(m) {
  const canvas = $('corner');
  const c = canvas.getContext('2d');
  c.clearRect(0, 0, canvas.width, canvas.height);
  if (!skeleton) return;
  const [w, h] = skeleton.image;
  const k = Math.min(canvas.width / w, canvas.height / h);
  const ox = (canvas.width - w * k) / 2, oy = (canvas.height - h * k) / 2;
  c.strokeStyle = '#4a505c';
  c.strokeRect(ox, oy, w * k, h * k);
  const o = m.outline;
  if (o.length >= 6) {
    c.beginPath();
    c.moveTo(ox + o[0] * k, oy + o[1] * k);
    for (let i = 2; i < o.length; i += 2) c.lineTo(ox + o[i] * k, oy + o[i + 1] * k);
    c.closePath();
    c.fillStyle = '#9aa3af55';
    c.fill();
    c.strokeStyle = '#e6e8eb';
    c.stroke();
  }
  c.font = '10px system-ui, sans-serif';
  for (const [name, l] of Object.entries(m.labels)) {
    c.fillStyle = LABEL_COLOURS[name] ?? '#ffffff';
    c.beginPath();
    c.arc(ox + l.x * k, oy + l.y * k, 3.5, 0, 2 * Math.PI);
    c.fill();
    const x = ox + l.x * k, right = x > canvas.width / 2;  // the name on the side with room
    c.textAlign = right ? 'right' : 'left';
    c.fillText(name.replace('_', ' '), right ? x - 5 : x + 5, oy + l.y * k - 4);
  }
}

// The readout: messages a second over the last second, latency as the newest message says.
const arrivals = [];
function onPose(m) {
  const now = Date.now();
  arrivals.push(now);
  while (arrivals.length > 0 && arrivals[0] < now - 1000) arrivals.shift();
  state.fps = arrivals.length;
  if (state.seq >= 0 && m.seq > state.seq + 1) state.missed += m.seq - state.seq - 1;
  state.seq = m.seq;
  state.frame = m.frame;
  state.serverLatencyMs = m.latency_ms;
  state.latencyMs = m.latency_ms + Math.max(0, now - m.sent_unix_ms);
  applyPose(m);
  drawCorner(m);
  $('readout').textContent = `frame ${m.frame} · ${state.fps} fps · latency ${state.latencyMs.toFixed(0)} ms` +
    ` (server ${m.latency_ms.toFixed(1)} ms) · missed ${state.missed}` + (m.person ? '' : ' · no person');
}

function connect() {
  const url = params.get('stream') ?? `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/stream`;
  const ws = new WebSocket(url);
  ws.onopen = () => {
    state.connected = true;
    $('status').textContent = 'connected';
  };
  socket = ws;
  ws.onclose = (e) => {
    state.connected = false;
    state.closed = { code: e.code, reason: e.reason };
    $('status').textContent = state.poses > 0 ? 'the stream ended' : 'disconnected';
  };
  ws.onerror = () => { $('status').textContent = 'stream error'; };
  ws.onmessage = (e) => {
    let m;
    try { m = JSON.parse(e.data); } catch { return fail('the server sent a message that is not JSON'); }
    ++state.messages;
    if (m.version !== PROTOCOL_VERSION) return fail(`the stream speaks version ${m.version}; this page ${PROTOCOL_VERSION}`);
    if (m.type === 'skeleton') {
      skeleton = m;
      state.skeleton = true;
      state.source = m.source;
      state.bones = m.bones.length;
      $('source').textContent = `${m.source} · ${m.image[0]}×${m.image[1]} at ${m.fps} fps · ${m.bones.length} bones`;
      loadAvatar(m);
    } else if (m.type === 'pose') {
      if (skeleton) onPose(m);
    }
  };
}

// Drawn only when something changed (a pose, the avatar, the camera, the window): the page is
// idle between poses, and leaves the CPU to the capture when both share a machine.
let dirty = true;
controls.addEventListener('change', () => { dirty = true; });
window.addEventListener('resize', () => { dirty = true; });
function render() {
  if (dirty) {
    dirty = false;
    resize();
    renderer.render(scene, camera);
  }
  requestAnimationFrame(render);
}
connect();
render();
