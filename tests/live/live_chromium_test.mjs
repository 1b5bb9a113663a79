#!/usr/bin/env node
// The live page (examples/viewer/live.html) in headless Chromium, driven by `geomocap live` on
// a video played at its rate (tests/capture's sequence):
// - the page loads without a console or page error, connects to the stream, gets the skeleton
//   and our avatar, and receives poses;
// - for every pose it applied, each of the avatar's bones lies where the stream says, within
//   1e-4 m (world positions read back from three.js's scene graph);
// - the header shows the frame rate and latency readout, the corner the silhouette and labels;
// - in a screenshot (grid and corner hidden) the figure is upright: the box of the pixels that
//   are not the plain background is clearly taller than wide and whole in the view; in 3D, the
//   head is well above the feet;
// - the command ends at the video's end with 0.
// - with --avatar, a second session drives that GLB through the bone maps: every driven bone
//   pair points as ours within 1e-3 rad; SIGINT ends it with 0.
//   node tests/live/live_chromium_test.mjs --geomocap BIN --video VIDEO --background PLATE [--avatar GLB] [--screenshot PNG]
// Chromium is /usr/bin/chromium or $CHROMIUM. Exit: 0 pass, 1 fail, 2 usage, 77 Chromium or the
// npm packages (playwright-core) not installed.

import { spawn } from 'node:child_process';
import { existsSync, statSync } from 'node:fs';
import { EXIT_FAIL, EXIT_USAGE, die, importPinned } from '../js/common.mjs';

const VIEWPORT = { width: 960, height: 540 };
const BACKGROUND = '#2b3038';   // live.js's
const TOLERANCE = 10;           // per channel, 0-255
const MIN_ASPECT = 1.3;         // the figure's pixel box: height / width at least this
const MAX_BONE_ERROR_M = 1e-4;
const MIN_POSES = 3;            // of the sequence's 90 frames: a loaded machine (or a sanitizer build) skips many as stale

const usage = 'usage: node tests/live/live_chromium_test.mjs --geomocap BIN --video VIDEO --background PLATE [--avatar GLB] [--screenshot PNG]';
const options = {};
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i += 2) {
  if (!['--geomocap', '--video', '--background', '--avatar', '--screenshot'].includes(argv[i]) || argv[i + 1] === undefined) die(EXIT_USAGE, usage);
  options[argv[i].slice(2)] = argv[i + 1];
}
if (!options.geomocap || !options.video || !options.background) die(EXIT_USAGE, usage);
for (const f of [options.video, options.background]) if (!existsSync(f)) die(EXIT_USAGE, `${f} is missing (the capture_sequence fixture makes it)`);
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';
if (!existsSync(chromiumPath)) {
  console.log(`SKIP: ${chromiumPath} not found (scripts/setup.sh installs Debian's chromium; $CHROMIUM names another)`);
  process.exit(77);
}
const { chromium } = await importPinned('playwright-core');

const failures = [];
let finalPoses = 0;
const started = Date.now();
const log = (text) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)} s] ${text}`);
const check = (ok, message) => { if (!ok) failures.push(message); return ok; };

// The command, waiting for the page before its first frame.
const children = new Set();
process.on('exit', () => { for (const c of children) c.kill('SIGKILL'); });
async function startLive(extra) {
  const child = spawn(options.geomocap, ['live', options.video, '--background', options.background, '--no-browser', '--wait-client', '--port', '0', ...extra],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  children.add(child);
  const session = { child, stderr: '' };
  child.stderr.on('data', (d) => { session.stderr += d; });
  session.exited = new Promise((resolve) => child.on('exit', (code, signal) => { children.delete(child); resolve(code ?? signal); }));
  session.url = await new Promise((resolve, reject) => {
    let stdout = '';
    child.stdout.on('data', (d) => {
      stdout += d;
      if (stdout.includes('\n')) resolve(stdout.slice(0, stdout.indexOf('\n')));
    });
    session.exited.then((code) => reject(new Error(`geomocap live exited with ${code} before printing a URL: ${session.stderr}`)));
    setTimeout(() => reject(new Error('geomocap live printed no URL within 10 s')), 10000).unref();
  });
  log(`geomocap live ${extra.join(' ')} serves ${session.url}`);
  return session;
}
const live = await startLive([]);
const url = live.url;

const browser = await chromium.launch({
  executablePath: chromiumPath,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-dev-shm-usage'],
});
try {
  const page = await browser.newPage({ viewport: VIEWPORT });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()} for ${r.url()}`); });
  await page.goto(`${url}?grid=0`);
  await page.waitForFunction(() => window.liveState?.poses >= 5 || window.liveState?.error || window.liveState?.closed, null, { timeout: 30000 });
  let s = await page.evaluate(() => window.liveState);
  check(!s.error, `the page reports "${s.error}"`);
  log(`connected; ${s.bones} bones, ${s.poses} poses applied`);

  // The screenshot mid-walk, grid and corner hidden; the corner and readout checked first.
  const readout = await page.textContent('#readout');
  check(/fps · latency \d+ ms/.test(readout), `the readout says "${readout}"`);
  const cornerInk = await page.$eval('#corner', (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) ++n;
    return n;
  });
  check(cornerInk > 500, `the corner shows nothing of the silhouette (${cornerInk} pixels drawn)`);
  await page.$eval('#corner', (c) => { c.hidden = true; });
  const shot = await page.locator('#view').screenshot();
  if (options.screenshot) {
    await page.$eval('#corner', (c) => { c.hidden = false; });
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    await page.screenshot({ path: options.screenshot });
    log(`screenshot in ${options.screenshot} (${statSync(options.screenshot).size} bytes)`);
  }
  const box = await page.evaluate(async ({ b64, background, tolerance }) => {
    const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const context = canvas.getContext('2d');
    context.drawImage(bitmap, 0, 0);
    const { data, width, height } = context.getImageData(0, 0, bitmap.width, bitmap.height);
    const bg = [1, 3, 5].map((i) => parseInt(background.slice(i, i + 2), 16));
    const f = { x0: width, y0: height, x1: -1, y1: -1, count: 0, width, height };
    for (let y = 2; y < height - 2; y++) {
      for (let x = 2; x < width - 2; x++) {
        const i = (y * width + x) * 4;
        if ([0, 1, 2].some((c) => Math.abs(data[i + c] - bg[c]) > tolerance)) {
          f.count++;
          f.x0 = Math.min(f.x0, x); f.x1 = Math.max(f.x1, x); f.y0 = Math.min(f.y0, y); f.y1 = Math.max(f.y1, y);
        }
      }
    }
    return f;
  }, { b64: shot.toString('base64'), background: BACKGROUND, tolerance: TOLERANCE });
  const w = box.x1 - box.x0 + 1, h = box.y1 - box.y0 + 1;
  check(box.count > 2000, `the screenshot shows almost no figure (${box.count} pixels)`);
  check(h / w >= MIN_ASPECT, `the figure's pixel box is ${w}x${h}: not upright (height / width ${(h / w).toFixed(2)} < ${MIN_ASPECT})`);
  check(box.x0 > 2 && box.y0 > 2 && box.x1 < box.width - 3 && box.y1 < box.height - 3, `the figure is cut by the view's edge: box ${JSON.stringify(box)}`);
  log(`screenshot: the figure's box ${w}x${h} px (${box.count} px)`);

  // The stream to its end: every pose applied lands within 1e-4 m.
  await page.waitForFunction(() => window.liveState.closed !== null, null, { timeout: 30000 });
  s = await page.evaluate(() => window.liveState);
  check(s.poses >= MIN_POSES, `the page applied ${s.poses} poses (${s.missed} missed); expected at least ${MIN_POSES}`);
  check(s.worstError <= MAX_BONE_ERROR_M, `a bone was ${s.worstError} m from its streamed position (at most ${MAX_BONE_ERROR_M})`);
  const p = s.positions;
  const headAboveFeet = p.Head[1] - Math.min(p.LeftFoot[1], p.RightFoot[1]);
  check(headAboveFeet > 0.9, `the head is only ${headAboveFeet.toFixed(3)} m above the lower foot: not upright`);
  check(s.latencyMs !== null && s.latencyMs < 1000, `latency readout ${s.latencyMs} ms`);
  finalPoses = s.poses;
  log(`${s.poses} poses applied, ${s.missed} missed, worst bone error ${s.worstError.toExponential(2)} m, last latency ${s.latencyMs} ms`);
  for (const problem of problems) check(false, problem);

  // --avatar: another GLB (our rig with Blender's bone frames, so rest rotations that are not
  // identity, found by its bone map) retargeted on the page: every driven bone pair points as
  // ours does. Ended by SIGINT once it has moved (exit 0).
  if (options.avatar) {
    const session = await startLive(['--avatar', options.avatar]);
    const other = await browser.newPage({ viewport: VIEWPORT });
    const otherProblems = [];
    other.on('console', (m) => { if (m.type() === 'error') otherProblems.push(`avatar page: console error: ${m.text()}`); });
    other.on('pageerror', (e) => otherProblems.push(`avatar page: page error: ${e.message}`));
    await other.goto(session.url);
    await other.waitForFunction(() => window.liveState?.poses >= 5 || window.liveState?.error || window.liveState?.closed, null, { timeout: 30000 });
    const a = await other.evaluate(() => window.liveState);
    session.child.kill('SIGINT');
    const avatarCode = await Promise.race([session.exited, new Promise((r) => setTimeout(() => r('no exit within 10 s'), 10000).unref())]);
    check(!a.error, `avatar page: "${a.error}"`);
    check(a.retargeted && a.drivenBones.length >= 15, `avatar page: ${a.drivenBones?.length} bones driven: ${a.drivenBones}`);
    check(a.poses >= MIN_POSES, `avatar page: ${a.poses} poses applied`);
    check(a.worstAngle < 1e-3, `avatar page: a driven bone points ${a.worstAngle} rad away from ours`);
    check(avatarCode === 0, `geomocap live --avatar exited with ${avatarCode} on SIGINT: ${session.stderr}`);
    log(`avatar: ${a.drivenBones.length} bones driven over ${a.poses} poses, worst direction ${a.worstAngle?.toExponential(2)} rad`);
    for (const problem of otherProblems) check(false, problem);
  }
} finally {
  await browser.close();
}
const code = await Promise.race([live.exited, new Promise((r) => setTimeout(() => r('no exit within 10 s'), 10000).unref())]);
check(code === 0, `geomocap live exited with ${code}: ${live.stderr}`);
// The page got every pose the command streamed (the count of frames streamed depends on the
// machine's load: stale frames are skipped; a page that keeps up misses none of the rest).
const streamedMatch = /(\d+) frames streamed/.exec(live.stderr);
if (check(streamedMatch !== null, `no summary from geomocap live: ${live.stderr}`)) {
  const streamed = Number(streamedMatch[1]);
  check(finalPoses >= streamed - 2, `the page applied ${finalPoses} of the ${streamed} poses streamed`);
  log(`${streamed} poses streamed, ${finalPoses} applied`);
}
log(live.stderr.trim().split('\n').at(-1) ?? '');
if (failures.length > 0) {
  for (const f of failures) console.error(`FAIL: ${f}`);
  process.exit(EXIT_FAIL);
}
log('PASS');
process.exit(0);
