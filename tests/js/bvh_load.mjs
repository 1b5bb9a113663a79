#!/usr/bin/env node
// Loads BVH files with three.js's BVHLoader, as a web viewer would, plays every frame with an
// AnimationMixer and checks what a user would see: the frame count, finite joint positions on
// every frame, and (optionally) a figure standing upright at the expected height (the highest
// joint above the lowest, along +Y: three.js is Y up, as the three preset writes).
//   node tests/js/bvh_load.mjs [--expect-frames N] [--expect-height M] FILE...
// Exit: 0 all pass, 1 a file fails, 2 usage or unreadable file, 77 packages not installed.

import { EXIT_FAIL, EXIT_USAGE, die, importPinned, readFileOrDie } from './common.mjs';

const usage = 'usage: node tests/js/bvh_load.mjs [--expect-frames N] [--expect-height M] FILE...';
const args = process.argv.slice(2);
let expectFrames = null;
let expectHeight = null;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--expect-frames') expectFrames = Number(args[++i]);
  else if (args[i] === '--expect-height') expectHeight = Number(args[++i]);
  else if (args[i].startsWith('-')) die(EXIT_USAGE, usage);
  else files.push(args[i]);
}
if (files.length === 0 || Number.isNaN(expectFrames) || Number.isNaN(expectHeight)) die(EXIT_USAGE, usage);

const THREE = await importPinned('three');
const { BVHLoader } = await importPinned('three', '/addons/loaders/BVHLoader.js');

// The standing height within this share (the head top is an End Site, which BVHLoader does not
// turn into a bone: the head joint sits a head's length below it).
const HEIGHT_TOLERANCE = 0.15;

let failed = false;
for (const file of files) {
  const text = readFileOrDie(file).toString('utf8');
  let result;
  try {
    result = new BVHLoader().parse(text);
  } catch (err) {
    console.error(`${file}: BVHLoader failed: ${err.message}`);
    failed = true;
    continue;
  }
  const { skeleton, clip } = result;
  const bones = skeleton.bones;
  const root = new THREE.Group();
  root.add(bones[0]);
  const mixer = new THREE.AnimationMixer(root);
  mixer.clipAction(clip).play();
  const frames = clip.tracks.length > 0 ? clip.tracks[0].times.length : 0;
  const problems = [];
  if (expectFrames !== null && frames !== expectFrames) problems.push(`${frames} frames, expected ${expectFrames}`);
  const heights = [];
  const dt = frames > 1 ? clip.duration / (frames - 1) : 0;
  const p = new THREE.Vector3();
  for (let f = 0; f < frames; f++) {
    mixer.setTime(f * dt);
    root.updateMatrixWorld(true);
    let low = Infinity;
    let high = -Infinity;
    for (const b of bones) {
      b.getWorldPosition(p);
      if (![p.x, p.y, p.z].every(Number.isFinite)) {
        problems.push(`frame ${f}: bone ${b.name} at a non-finite position`);
        break;
      }
      low = Math.min(low, p.y);
      high = Math.max(high, p.y);
    }
    heights.push(high - low);
  }
  heights.sort((a, b) => a - b);
  const median = heights.length ? heights[Math.floor(heights.length / 2)] : 0;
  if (expectHeight !== null && !(Math.abs(median - expectHeight) <= HEIGHT_TOLERANCE * expectHeight)) {
    problems.push(`median standing height ${median.toFixed(3)} along +Y, expected ${expectHeight} within ${HEIGHT_TOLERANCE * 100} %`);
  }
  if (problems.length > 0) {
    console.error(`${file}: ${problems.slice(0, 5).join('; ')}`);
    failed = true;
  } else {
    console.log(`${file}: ${bones.length} bones, ${frames} frames, ${clip.duration.toFixed(2)} s, median height ${median.toFixed(3)} (Y up)`);
  }
}
process.exit(failed ? EXIT_FAIL : 0);
