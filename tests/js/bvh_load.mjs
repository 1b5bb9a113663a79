#!/usr/bin/env node
// Loads BVH files with three.js's BVHLoader, as a web viewer would, plays every frame with an
// AnimationMixer and checks what a user would see: the frame count, finite joint positions on
// every frame, and (optionally) a figure standing upright at the expected height (the highest
// joint above the lowest, along +Y: three.js is Y up, as the three preset writes) and on the
// floor: in every contact frame (the lowest foot bone, one named *Foot*, *Toe* or *Ankle* or
// the End Site below one, moving under 0.25 file units a second horizontally) that bone within
// TOL of y = 0.
//   node tests/js/bvh_load.mjs [--expect-frames N] [--expect-height M] [--floor TOL] FILE...
// Exit: 0 all pass, 1 a file fails, 2 usage or unreadable file, 77 packages not installed.

import { EXIT_FAIL, EXIT_USAGE, die, importPinned, readFileOrDie } from './common.mjs';

const usage = 'usage: node tests/js/bvh_load.mjs [--expect-frames N] [--expect-height M] [--floor TOL] FILE...';
const args = process.argv.slice(2);
let expectFrames = null;
let expectHeight = null;
let floor = null;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--expect-frames') expectFrames = Number(args[++i]);
  else if (args[i] === '--expect-height') expectHeight = Number(args[++i]);
  else if (args[i] === '--floor') floor = Number(args[++i]);
  else if (args[i].startsWith('-')) die(EXIT_USAGE, usage);
  else files.push(args[i]);
}
if (files.length === 0 || Number.isNaN(expectFrames) || Number.isNaN(expectHeight) || Number.isNaN(floor)) die(EXIT_USAGE, usage);

const THREE = await importPinned('three');
const { BVHLoader } = await importPinned('three', '/addons/loaders/BVHLoader.js');

// The standing height within this share (of the highest and lowest bones: the head top and a
// toe tip are joints of our files, but a pose stands a little lower than its rest height).
const HEIGHT_TOLERANCE = 0.15;
const CONTACT_SPEED = 0.25;  // file units a second
const isFootName = (name) => /foot|toe|ankle/i.test(name);
const isFoot = (bone) => isFootName(bone.name) || (bone.name === 'ENDSITE' && bone.parent !== null && isFootName(bone.parent.name));
const footName = (bone) => (bone.name === 'ENDSITE' ? `${bone.parent.name} End Site` : bone.name);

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
  const lowestFoot = [];  // per frame: { name, p }
  const dt = frames > 1 ? clip.duration / (frames - 1) : 0;
  const p = new THREE.Vector3();
  for (let f = 0; f < frames; f++) {
    mixer.setTime(f * dt);
    root.updateMatrixWorld(true);
    let low = Infinity;
    let high = -Infinity;
    let foot = null;
    for (const b of bones) {
      b.getWorldPosition(p);
      if (![p.x, p.y, p.z].every(Number.isFinite)) {
        problems.push(`frame ${f}: bone ${b.name} at a non-finite position`);
        break;
      }
      low = Math.min(low, p.y);
      high = Math.max(high, p.y);
      if (isFoot(b) && (foot === null || p.y < foot.p.y)) foot = { name: footName(b), p: p.clone() };
    }
    heights.push(high - low);
    lowestFoot.push(foot);
  }
  let floorText = '';
  if (floor !== null) {
    const contacts = [];
    for (let f = 0; f < frames; f++) {
      const a = lowestFoot[f];
      if (a === null) continue;
      const speeds = [f - 1, f + 1].filter((k) => k >= 0 && k < frames && lowestFoot[k] !== null)
        .map((k) => Math.hypot(lowestFoot[k].p.x - a.p.x, lowestFoot[k].p.z - a.p.z) / dt);
      if (speeds.length > 0 && Math.min(...speeds) < CONTACT_SPEED) contacts.push({ f, name: a.name, y: a.p.y });
    }
    if (contacts.length === 0) {
      problems.push('no contact frame: no foot bone is ever still (or none is named *Foot*, *Toe*, *Ankle*)');
    } else {
      const worst = contacts.reduce((w, c) => (Math.abs(c.y) > Math.abs(w.y) ? c : w));
      const sorted = contacts.map((c) => Math.abs(c.y)).sort((a, b) => a - b);
      floorText = `, ${contacts.length} contact frames: lowest foot median ${sorted[Math.floor(sorted.length / 2)].toFixed(4)}, ` +
        `worst ${worst.y.toFixed(4)} (${worst.name}, frame ${worst.f}) from y = 0`;
      if (Math.abs(worst.y) > floor) problems.push(`lowest foot ${worst.y.toFixed(4)} from the floor at frame ${worst.f} (${worst.name}), more than ${floor}${floorText}`);
    }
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
    console.log(`${file}: ${bones.length} bones, ${frames} frames, ${clip.duration.toFixed(2)} s, median height ${median.toFixed(3)} (Y up)${floorText}`);
  }
}
process.exit(failed ? EXIT_FAIL : 0);
