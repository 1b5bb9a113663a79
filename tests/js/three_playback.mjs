#!/usr/bin/env node
// Plays geomocap's glTF/GLB and FBX exports in three.js (GLTFLoader or FBXLoader, then an
// AnimationMixer) and compares every joint's world position with the positions the
// exporter's test wrote beside each file. Every frame is checked, keys and in-between
// frames of a reduced file alike: it costs well under a second. An FBX's positions are
// taken in metres through its GlobalSettings' UnitScaleFactor (centimetres per unit, which
// FBXLoader keeps in userData and does not apply), as an application would.
//   node tests/js/three_playback.mjs DIR   (DIR/manifest.tsv: file<TAB>positions.csv<TAB>tolerance_m)
// Positions CSV: frame,time_s,node,x,y,z, one row per joint node per frame, world metres; a
// node is named as in the file, or given as #INDEX where names repeat (avatars often name a
// mesh node like the bone it hangs from).
// Exit: 0 all pass, 1 a file fails, 2 usage or unreadable file, 77 packages not installed.

import path from 'node:path';
import { readFileSync } from 'node:fs';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { EXIT_FAIL, EXIT_USAGE, die, importPinned, readFileOrDie, readManifest } from './common.mjs';

const DURATION_TOLERANCE_S = 1e-4;

const args = process.argv.slice(2);
if (args.length !== 1 || args[0].startsWith('-')) die(EXIT_USAGE, 'usage: node tests/js/three_playback.mjs DIR');
const entries = readManifest(args[0]);

const THREE = await importPinned('three');
const { GLTFLoader } = await importPinned('three', '/addons/loaders/GLTFLoader.js');
const { FBXLoader } = await importPinned('three', '/addons/loaders/FBXLoader.js');

function readPositions(file) {
  const lines = readFileOrDie(file).toString('utf8').split('\n').filter((l) => l !== '');
  const header = 'frame,time_s,node,x,y,z';
  if (lines[0] !== header) die(EXIT_USAGE, `${file}: first line is not "${header}"`);
  const frames = new Map();
  for (let i = 1; i < lines.length; i++) {
    const [frame, time, node, x, y, z] = lines[i].split(',');
    const numbers = [frame, time, x, y, z].map(Number);
    if (node === undefined || numbers.some((n) => !Number.isFinite(n))) die(EXIT_USAGE, `${file}:${i + 1}: malformed row`);
    if (!frames.has(numbers[0])) frames.set(numbers[0], { frame: numbers[0], time: numbers[1], positions: new Map() });
    frames.get(numbers[0]).positions.set(node, new THREE.Vector3(numbers[2], numbers[3], numbers[4]));
  }
  if (frames.size === 0) die(EXIT_USAGE, `${file}: no rows`);
  const sorted = [...frames.values()].sort((a, b) => a.frame - b.frame);
  if (sorted.some((f, i) => i > 0 && !(f.time > sorted[i - 1].time))) die(EXIT_USAGE, `${file}: frame times do not increase with frame`);
  return sorted;
}

// FileLoader reports progress with the DOM's ProgressEvent, which node lacks.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, { lengthComputable = false, loaded = 0, total = 0 } = {}) {
    super(type);
    Object.assign(this, { lengthComputable, loaded, total });
  }
};

// Textures need the DOM's image decoding, which node lacks; joint positions do not depend on
// them, so every texture loads as an empty one.
class NoTextures {
  name = 'geomocap_no_textures';
  loadTexture() {
    return Promise.resolve(new THREE.Texture());
  }
}

function loadGltf(file) {
  const manager = new THREE.LoadingManager();
  // Node 20's fetch has no file: scheme, so a .gltf's external buffers, which
  // GLTFLoader resolves against resourcePath as it would in a browser, are
  // handed to it as data: URIs, which node's fetch does read.
  manager.setURLModifier((url) => (url.startsWith('file:')
    ? `data:application/octet-stream;base64,${readFileSync(fileURLToPath(url)).toString('base64')}`
    : url));
  const bytes = readFileOrDie(file);
  const arrayBuffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const resourcePath = pathToFileURL(path.dirname(path.resolve(file))).href + '/';
  const loader = new GLTFLoader(manager).register(() => new NoTextures());
  return new Promise((resolve, reject) => loader.parse(arrayBuffer, resourcePath, resolve, reject));
}

// FBXLoader's scene, the file's animation name check and its unit: { scene, animations, metresPerUnit }.
function loadFbx(file) {
  const bytes = readFileOrDie(file);
  const arrayBuffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const scene = new FBXLoader().parse(arrayBuffer, pathToFileURL(path.dirname(path.resolve(file))).href + '/');
  const cmPerUnit = scene.userData.unitScaleFactor ?? 1;
  return { scene, animations: scene.animations, metresPerUnit: cmPerUnit / 100 };
}

// FBX objects by name (FBXLoader names bones and meshes after the file's models; our names
// need no sanitising). Skinned meshes' bones must be joint objects.
function checkFbxSkins(scene, jointObjects, problems) {
  const meshes = [];
  scene.traverse((o) => { if (o.isSkinnedMesh) meshes.push(o); });
  if (meshes.length === 0) problems.push('FBXLoader made no SkinnedMesh');
  for (const mesh of meshes) {
    const foreign = mesh.skeleton.bones.filter((b) => !jointObjects.has(b)).length;
    if (foreign > 0 || mesh.skeleton.bones.length === 0) {
      problems.push(`SkinnedMesh "${mesh.name}" has ${mesh.skeleton.bones.length} bones, ${foreign} not joints`);
    }
  }
}

async function checkFbxFile({ file, positions, tolerance }) {
  const name = path.basename(file);
  const frames = readPositions(positions);
  const problems = [];
  const saved = { warn: console.warn, error: console.error };
  console.warn = console.error = (...params) => problems.push(`three.js said: ${params.join(' ')}`);
  try {
    let loaded;
    try {
      loaded = loadFbx(file);
    } catch (err) {
      problems.push(`FBXLoader failed: ${err?.message ?? err}`);
      return report(name, problems);
    }
    const { scene, animations, metresPerUnit } = loaded;
    const objects = new Map();
    const repeated = new Set();
    scene.traverse((o) => {
      if (o.name === '') return;
      if (objects.has(o.name)) repeated.add(o.name);
      objects.set(o.name, o);
    });
    const jointNames = new Set(frames.flatMap((f) => [...f.positions.keys()]));
    for (const n of repeated) if (jointNames.has(n)) problems.push(`two objects are named "${n}"`);
    const missing = [...jointNames].filter((n) => !objects.has(n));
    if (missing.length > 0) problems.push(`joints not in the scene: ${missing.join(', ')}`);
    const jointObjects = new Set([...jointNames].filter((n) => objects.has(n)).map((n) => objects.get(n)));
    checkFbxSkins(scene, jointObjects, problems);
    if (animations.length !== 1) problems.push(`${animations.length} animations, expected 1`);
    if (animations.length === 0) return report(name, problems);
    const clip = animations[0];
    const lastTime = frames[frames.length - 1].time;
    if (Math.abs(clip.duration - lastTime) > DURATION_TOLERANCE_S) {
      problems.push(`animation lasts ${clip.duration} s, last frame is at ${lastTime} s`);
    }
    const mixer = new THREE.AnimationMixer(scene);
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce);
    action.clampWhenFinished = true;
    action.play();
    const world = new THREE.Vector3();
    let worst = { error: 0, node: '', frame: 0 };
    const notFinite = new Set();
    for (const f of frames) {
      mixer.setTime(f.time);
      scene.updateMatrixWorld(true);
      for (const [node, expected] of f.positions) {
        const object = objects.get(node);
        if (object === undefined) continue;
        const error = object.getWorldPosition(world).multiplyScalar(metresPerUnit).distanceTo(expected);
        if (!Number.isFinite(error)) notFinite.add(node);
        else if (error >= worst.error) worst = { error, node, frame: f.frame };
      }
    }
    if (notFinite.size > 0) problems.push(`world position not finite for ${[...notFinite].join(', ')}`);
    if (worst.error > tolerance) problems.push(`max error ${worst.error} m exceeds ${tolerance} m`);
    console.log(`${name}: ${frames.length} frames, ${jointNames.size} joints, ${metresPerUnit} m a unit, ` +
      `max error ${worst.error.toExponential(2)} m (${worst.node} at frame ${worst.frame}), tolerance ${tolerance} m`);
    return report(name, problems);
  } finally {
    Object.assign(console, saved);
  }
}

// The objects GLTFLoader made for the file's nodes, by node index.
function objectsByNodeIndex(gltf) {
  const byIndex = new Map();
  gltf.scene.traverse((object) => {
    const nodeIndex = gltf.parser.associations.get(object)?.nodes;
    if (nodeIndex !== undefined) byIndex.set(nodeIndex, object);
  });
  return byIndex;
}

// The same by the names in the file (three renames nodes: sanitised, made unique, so
// Object3D.name would not find a name with a '.' or ' ' in it), and by "#INDEX". A name two
// nodes share cannot be looked up: a CSV that uses one is a problem, a file that has one is not.
function objectsByFileName(gltf, byIndex, wanted, problems) {
  const byName = new Map();
  const repeated = new Set();
  for (const [nodeIndex, object] of byIndex) {
    byName.set(`#${nodeIndex}`, object);
    const name = gltf.parser.json.nodes[nodeIndex].name;
    if (name === undefined) continue;
    if (byName.has(name)) repeated.add(name);
    byName.set(name, object);
  }
  for (const name of repeated) {
    if (wanted.has(name)) problems.push(`two nodes are named "${name}"`);
  }
  return byName;
}

// Every node the file skins must have become a SkinnedMesh whose skeleton is
// exactly the joint nodes (the CSV lists every joint node).
function checkSkins(gltf, byIndex, jointObjects, problems) {
  gltf.parser.json.nodes.forEach((nodeDef, nodeIndex) => {
    if (nodeDef.skin === undefined) return;
    const node = byIndex.get(nodeIndex);
    // A mesh of several primitives becomes a Group of SkinnedMeshes.
    const meshes = node?.isSkinnedMesh ? [node] : (node?.children ?? []).filter((c) => c.isSkinnedMesh);
    if (meshes.length === 0) {
      problems.push(`node "${nodeDef.name}" has a skin but three made no SkinnedMesh of it`);
      return;
    }
    for (const mesh of meshes) {
      const bones = mesh.skeleton?.bones ?? [];
      const foreign = bones.filter((b) => !jointObjects.has(b)).length;
      if (bones.length !== jointObjects.size || foreign > 0) {
        problems.push(`SkinnedMesh "${nodeDef.name}" has ${bones.length} bones (${foreign} not joint nodes), ` +
          `expected the ${jointObjects.size} joint nodes`);
      }
    }
  });
}

async function checkFile({ file, positions, tolerance, baseline }) {
  const name = path.basename(file);
  const frames = readPositions(positions);
  const problems = [];

  // A three.js warning (unbound track, unknown extension, skinning disabled...)
  // means a reader deviated from what the file meant, even where positions agree.
  const saved = { warn: console.warn, error: console.error };
  console.warn = console.error = (...params) => problems.push(`three.js said: ${params.join(' ')}`);
  try {
    const gltf = await loadGltf(file).catch((err) => {
      problems.push(`GLTFLoader failed: ${err?.message ?? err}`);
      return null;
    });
    if (gltf === null) return report(name, problems);

    const byIndex = objectsByNodeIndex(gltf);
    const jointNames = new Set(frames.flatMap((f) => [...f.positions.keys()]));
    const objects = objectsByFileName(gltf, byIndex, jointNames, problems);
    const missing = [...jointNames].filter((n) => !objects.has(n));
    if (missing.length > 0) problems.push(`nodes not in the scene: ${missing.join(', ')}`);
    const jointObjects = new Set([...jointNames].filter((n) => objects.has(n)).map((n) => objects.get(n)));
    // An avatar we added an animation to (a baseline entry) keeps its own skins and clips:
    // ours is the first animation, the one a page plays as animations[0].
    if (baseline === null) {
      checkSkins(gltf, byIndex, jointObjects, problems);
      if (gltf.animations.length !== 1) problems.push(`${gltf.animations.length} animations, expected 1`);
    }
    if (gltf.animations.length === 0) return report(name, problems);
    const clip = gltf.animations[0];
    const lastTime = frames[frames.length - 1].time;
    if (Math.abs(clip.duration - lastTime) > DURATION_TOLERANCE_S) {
      problems.push(`animation lasts ${clip.duration} s, last frame is at ${lastTime} s`);
    }

    const mixer = new THREE.AnimationMixer(gltf.scene);
    const action = mixer.clipAction(clip);
    // LoopRepeat (the default) would wrap the last frame's time to 0; clamping
    // holds it at the end. It also pauses the action there, which is why the
    // frames are visited in time order with the last one last.
    action.setLoop(THREE.LoopOnce);
    action.clampWhenFinished = true;
    action.play();

    const world = new THREE.Vector3();
    const notFinite = new Set();
    let worst = { error: 0, node: '', frame: 0 };
    for (const f of frames) {
      mixer.setTime(f.time);
      gltf.scene.updateMatrixWorld(true);
      for (const [node, expected] of f.positions) {
        const object = objects.get(node);
        if (object === undefined) continue;
        const error = object.getWorldPosition(world).distanceTo(expected);
        if (!Number.isFinite(error)) notFinite.add(node);
        else if (error >= worst.error) worst = { error, node, frame: f.frame };
      }
    }
    if (notFinite.size > 0) problems.push(`world position not finite for ${[...notFinite].join(', ')}`);
    if (worst.error > tolerance) problems.push(`max error ${worst.error} m exceeds ${tolerance} m`);
    console.log(`${name}: ${frames.length} frames, ${jointNames.size} nodes, ` +
      `max error ${worst.error.toExponential(2)} m (${worst.node} at frame ${worst.frame}), tolerance ${tolerance} m`);
    return report(name, problems);
  } finally {
    Object.assign(console, saved);
  }
}

function report(name, problems) {
  for (const p of problems) console.log(`  ${p}`);
  console.log(`${name}: ${problems.length === 0 ? 'PASS' : 'FAIL'}`);
  return problems.length === 0;
}

let failed = false;
for (const entry of entries) {
  const fbx = entry.file.toLowerCase().endsWith('.fbx');
  if (!(await (fbx ? checkFbxFile(entry) : checkFile(entry)))) failed = true;
}
process.exit(failed ? EXIT_FAIL : 0);
