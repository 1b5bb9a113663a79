#!/usr/bin/env node
// One clip written in several formats, read by three.js's own loaders (BVHLoader, GLTFLoader,
// FBXLoader) as a web page would: the same joint names and count in every file, and every
// joint at the same world position in every file at every frame (within TOL metres; default
// 1 mm), and the same length.
//   node tests/js/same_skeleton.mjs [--tolerance TOL] [--bvh-unit M] FILE.bvh FILE.glb FILE.fbx ...
// A BVH's joints are its bones other than BVHLoader's ENDSITE bones, in metres times --bvh-unit
// (metres per file unit, 1 by default: the three preset's metres); a glTF's are its skin's
// joints, in metres; an FBX's its bones, in metres by the file's UnitScaleFactor.
// Exit: 0 all agree, 1 they differ, 2 usage or unreadable file, 77 packages not installed.

import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { EXIT_FAIL, EXIT_USAGE, die, importPinned, readFileOrDie } from './common.mjs';

const usage = 'usage: node tests/js/same_skeleton.mjs [--tolerance TOL] [--bvh-unit M] FILE FILE...';
const args = process.argv.slice(2);
let tolerance = 1e-3;
let bvhUnit = 1;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--tolerance') tolerance = Number(args[++i]);
  else if (args[i] === '--bvh-unit') bvhUnit = Number(args[++i]);
  else if (args[i].startsWith('-')) die(EXIT_USAGE, usage);
  else files.push(args[i]);
}
if (files.length < 2 || !(tolerance > 0) || !(bvhUnit > 0)) die(EXIT_USAGE, usage);

const THREE = await importPinned('three');
const { BVHLoader } = await importPinned('three', '/addons/loaders/BVHLoader.js');
const { GLTFLoader } = await importPinned('three', '/addons/loaders/GLTFLoader.js');
const { FBXLoader } = await importPinned('three', '/addons/loaders/FBXLoader.js');

const DURATION_TOLERANCE_S = 1e-4;

function arrayBufferOf(file) {
  const bytes = readFileOrDie(file);
  return bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
}

// { root, joints: Map(name -> Object3D), clip, metresPerUnit }
async function load(file) {
  const ext = path.extname(file).toLowerCase();
  if (ext === '.bvh') {
    const { skeleton, clip } = new BVHLoader().parse(readFileOrDie(file).toString('utf8'));
    const root = new THREE.Group();
    root.add(skeleton.bones[0]);
    const joints = new Map(skeleton.bones.filter((b) => b.name !== 'ENDSITE').map((b) => [b.name, b]));
    return { root, joints, clip, metresPerUnit: bvhUnit };
  }
  if (ext === '.glb' || ext === '.gltf') {
    const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(arrayBufferOf(file),
      pathToFileURL(path.dirname(path.resolve(file))).href + '/', resolve, reject));
    const joints = new Map();
    const skins = gltf.parser.json.skins ?? [];
    const jointIndices = new Set(skins.flatMap((s) => s.joints));
    gltf.scene.traverse((o) => {
      const index = gltf.parser.associations.get(o)?.nodes;
      if (index !== undefined && jointIndices.has(index)) joints.set(gltf.parser.json.nodes[index].name, o);
    });
    return { root: gltf.scene, joints, clip: gltf.animations[0], metresPerUnit: 1 };
  }
  if (ext === '.fbx') {
    const scene = new FBXLoader().parse(arrayBufferOf(file), '');
    const joints = new Map();
    scene.traverse((o) => { if (o.isBone) joints.set(o.name, o); });
    return { root: scene, joints, clip: scene.animations[0], metresPerUnit: (scene.userData.unitScaleFactor ?? 1) / 100 };
  }
  die(EXIT_USAGE, `${file}: not a .bvh, .glb, .gltf or .fbx file`);
}

const problems = [];
const loaded = [];
const saved = { warn: console.warn, error: console.error };
console.warn = console.error = (...params) => problems.push(`three.js said: ${params.join(' ')}`);
for (const file of files) {
  try {
    loaded.push({ file, ...(await load(file)) });
  } catch (err) {
    problems.push(`${file}: the loader failed: ${err?.message ?? err}`);
  }
}
Object.assign(console, saved);

if (problems.length === 0) {
  const first = loaded[0];
  const names = [...first.joints.keys()].sort();
  for (const l of loaded.slice(1)) {
    const other = [...l.joints.keys()].sort();
    const missing = names.filter((n) => !l.joints.has(n));
    const extra = other.filter((n) => !first.joints.has(n));
    if (missing.length > 0 || extra.length > 0) {
      problems.push(`${path.basename(l.file)}: ${other.length} joints against ${names.length} in ${path.basename(first.file)}; ` +
        `missing ${missing.join(' ') || '-'}, extra ${extra.join(' ') || '-'}`);
    }
  }
  for (const l of loaded) {
    if (!l.clip) problems.push(`${path.basename(l.file)}: no animation`);
    else if (Math.abs(l.clip.duration - first.clip.duration) > DURATION_TOLERANCE_S) {
      problems.push(`${path.basename(l.file)}: lasts ${l.clip.duration} s, ${path.basename(first.file)} ${first.clip.duration} s`);
    }
  }
  if (problems.length === 0) {
    // The frames: the BVH's (or the first clip's) key times.
    const times = first.clip.tracks[0].times;
    for (const l of loaded) {
      l.mixer = new THREE.AnimationMixer(l.root);
      const action = l.mixer.clipAction(l.clip);
      action.setLoop(THREE.LoopOnce);
      action.clampWhenFinished = true;
      action.play();
    }
    const a = new THREE.Vector3();
    const b = new THREE.Vector3();
    const worst = loaded.map(() => ({ error: 0, joint: '', frame: 0 }));
    times.forEach((t, frame) => {
      for (const l of loaded) {
        l.mixer.setTime(t);
        l.root.updateMatrixWorld(true);
      }
      for (const name of names) {
        first.joints.get(name).getWorldPosition(a).multiplyScalar(first.metresPerUnit);
        loaded.forEach((l, i) => {
          if (i === 0) return;
          const error = l.joints.get(name).getWorldPosition(b).multiplyScalar(l.metresPerUnit).distanceTo(a);
          if (!(error <= worst[i].error)) worst[i] = { error, joint: name, frame };
        });
      }
    });
    loaded.forEach((l, i) => {
      if (i === 0) return;
      const w = worst[i];
      console.log(`${path.basename(l.file)} vs ${path.basename(first.file)}: ${names.length} joints, ${times.length} frames, ` +
        `max distance ${w.error.toExponential(2)} m (${w.joint}, frame ${w.frame})`);
      if (!(w.error <= tolerance)) problems.push(`${path.basename(l.file)}: ${w.joint} ${w.error} m from ${path.basename(first.file)}'s at frame ${w.frame}`);
    });
  }
}
for (const p of problems) console.log(`  ${p}`);
console.log(`same_skeleton: ${problems.length === 0 ? 'PASS' : 'FAIL'}: ${files.map((f) => path.basename(f)).join(', ')}`);
process.exit(problems.length === 0 ? 0 : EXIT_FAIL);
