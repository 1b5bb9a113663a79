#!/usr/bin/env node
// The clip viewer (examples/viewer) in headless Chromium, on clips the pipeline made:
// - `geomocap view` serves the page and the clip on 127.0.0.1 (content types, 404 for anything
//   else, no way out of its folders, GET only), prints the URL, and stops on SIGTERM with 0;
// - the page, served with a GLB, a .gltf (its .bin beside it) and a BVH, and opened as a file with
//   a GLB picked, a .gltf picked with its .bin and a BVH dropped, loads without a console or page error, plays (time advances,
//   pauses, scrubs to a frame) and moves the hands and feet;
// - its pixels show the figure upright: the box of the pixels that are not the page's plain
//   background, with grid and axes hidden, is clearly taller than wide, whole in the view, and
//   its bottom (the feet) lies on the grid, found as the pixels the grid adds when shown.
//   node tests/viewer/viewer_test.mjs --geomocap BIN --clips DIR [--screenshot PNG]
// DIR holds clip.glb, clip.bvh and clip_split.gltf/.bin (tests/viewer/CMakeLists.txt makes them).
// Chromium is /usr/bin/chromium or $CHROMIUM. Exit: 0 pass, 1 fail, 2 usage, 77 Chromium or the
// npm packages (playwright-core) not installed.

import { spawn, spawnSync } from 'node:child_process';
import { existsSync, readFileSync, statSync } from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { EXIT_FAIL, EXIT_USAGE, die, importPinned } from '../js/common.mjs';

const VIEWPORT = { width: 960, height: 540 };
const BACKGROUND_TOLERANCE = 10;  // per channel, 0-255: antialiasing and colour conversion
const MIN_ASPECT = 1.3;           // the figure's pixel box: height / width at least this
const LOAD_TIMEOUT_MS = 20000;

const usage = 'usage: node tests/viewer/viewer_test.mjs --geomocap BIN --clips DIR [--screenshot PNG]';
const options = {};
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i += 2) {
  if (!['--geomocap', '--clips', '--screenshot'].includes(argv[i]) || argv[i + 1] === undefined) die(EXIT_USAGE, usage);
  options[argv[i].slice(2)] = argv[i + 1];
}
if (!options.geomocap || !options.clips) die(EXIT_USAGE, usage);
const clips = {
  glb: path.resolve(options.clips, 'clip.glb'),
  gltf: path.resolve(options.clips, 'clip_split.gltf'),
  bvh: path.resolve(options.clips, 'clip.bvh'),
};
for (const file of Object.values(clips)) if (!existsSync(file)) die(EXIT_USAGE, `${file} is missing (the viewer_clip fixture makes it)`);
const viewerDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../examples/viewer');

const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';
if (!existsSync(chromiumPath)) {
  console.log(`SKIP: ${chromiumPath} not found (scripts/setup.sh installs Debian's chromium; $CHROMIUM names another)`);
  process.exit(77);
}
const { chromium } = await importPinned('playwright-core');

const failures = [];
const started = Date.now();
const log = (text) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)} s] ${text}`);
function check(condition, message) {
  if (!condition) failures.push(message);
  return condition;
}

// ---- geomocap view: the command and its server --------------------------------------------

// Servers still running when this script ends (an exception, a failed check that exits) are killed.
const servers = new Set();
process.on('exit', () => { for (const child of servers) child.kill('SIGKILL'); });

function startServer(clip) {
  const child = spawn(options.geomocap, ['view', clip, '--no-browser', '--port', '0', '--quiet'], { stdio: ['ignore', 'pipe', 'pipe'] });
  servers.add(child);
  child.on('exit', () => servers.delete(child));
  let stderr = '';
  child.stderr.on('data', (d) => { stderr += d; });
  const exited = new Promise((resolve) => {
    child.on('exit', (code, signal) => resolve({ code, signal, stderr }));
    child.on('error', (err) => resolve({ code: null, signal: err.message, stderr }));
  });
  const url = new Promise((resolve, reject) => {
    let stdout = '';
    child.stdout.on('data', (d) => {
      stdout += d;
      if (stdout.includes('\n')) resolve(stdout.slice(0, stdout.indexOf('\n')));
    });
    exited.then(({ code }) => reject(new Error(`geomocap view ${clip} exited with ${code} before printing a URL: ${stderr}`)));
    setTimeout(() => reject(new Error(`geomocap view ${clip} printed no URL within 10 s`)), 10000);
  });
  return { child, exited, url };
}

async function stopServer(server, label) {
  const started = Date.now();
  server.child.kill('SIGTERM');
  const timeout = new Promise((resolve) => setTimeout(() => resolve(null), 5000));
  const result = await Promise.race([server.exited, timeout]);
  if (!check(result !== null, `${label}: geomocap view did not stop within 5 s of SIGTERM`)) {
    server.child.kill('SIGKILL');
    return;
  }
  check(result.code === 0, `${label}: geomocap view exited with ${result.code ?? result.signal} on SIGTERM: ${result.stderr}`);
  log(`${label}: stopped ${Date.now() - started} ms after SIGTERM`);
}

// One raw HTTP/1.1 exchange (fetch would normalise the paths this tries to escape with).
function rawRequest(port, head) {
  return new Promise((resolve, reject) => {
    const socket = net.connect(port, '127.0.0.1');
    const chunks = [];
    socket.on('data', (d) => chunks.push(d));
    socket.on('end', () => {
      const response = Buffer.concat(chunks);
      const split = response.indexOf('\r\n\r\n');
      const headText = response.subarray(0, split).toString('latin1');
      const headers = Object.fromEntries(headText.split('\r\n').slice(1).map((l) => [l.slice(0, l.indexOf(':')).toLowerCase(), l.slice(l.indexOf(':') + 1).trim()]));
      resolve({ status: Number(headText.split(' ')[1]), headers, body: response.subarray(split + 4) });
    });
    socket.on('error', reject);
    socket.write(head);
  });
}

async function checkServer(url, clip) {
  const port = Number(new URL(url).port);
  const get = (target, host = `127.0.0.1:${port}`, method = 'GET') =>
    rawRequest(port, `${method} ${target} HTTP/1.1\r\nHost: ${host}\r\nConnection: close\r\n\r\n`);
  const expect = async (target, status, type, extra = {}) => {
    const r = await get(target, extra.host, extra.method);
    check(r.status === status, `server: ${extra.method ?? 'GET'} ${target}${extra.host ? ` (Host ${extra.host})` : ''}: status ${r.status}, expected ${status}`);
    if (type) check(r.headers['content-type'] === type, `server: ${target}: Content-Type ${r.headers['content-type']}, expected ${type}`);
    if (status === 200) check(Number(r.headers['content-length']) === r.body.length, `server: ${target}: Content-Length does not match the body`);
    return r;
  };
  await expect('/', 200, 'text/html; charset=utf-8');
  await expect('/viewer.bundle.js', 200, 'text/javascript; charset=utf-8');
  const glb = await expect(`/clip/${path.basename(clip)}?x=1`, 200, 'model/gltf-binary');
  check(glb.body.equals(readFileSync(clip)), 'server: the clip served differs from the file');
  await expect('/clip/points.csv', 404);  // beside the clip, but a GLB needs no siblings
  await expect('/clip/', 404);
  await expect('/missing.html', 404);
  await expect('/../CMakeLists.txt', 404);
  await expect('/clip/../clip.bvh', 404);
  await expect('/%2e%2e/CMakeLists.txt', 404);
  await expect('/clip/..%2Fpoints.csv', 404);
  await expect('/clip/%2e%2e%2f%2e%2e%2fCMakeLists.txt', 404);
  await expect('/.hidden', 404);
  await expect('/', 405, null, { method: 'POST' });
  await expect('/', 405, null, { method: 'HEAD' });
  await expect('/', 403, null, { host: 'example.com' });
  // A client that connects and says nothing must not hold up the others.
  const idle = net.connect(port, '127.0.0.1');
  await new Promise((resolve) => idle.on('connect', resolve));
  await expect('/', 200, 'text/html; charset=utf-8');
  idle.destroy();
}

function checkCliErrors() {
  const said = (r) => `exit ${r.status ?? r.error?.message}, stderr "${String(r.stderr ?? '').trim()}"`;
  const run = (...args) => spawnSync(options.geomocap, ['view', ...args, '--no-browser'], { encoding: 'utf8', timeout: 10000 });
  const missing = path.join(options.clips, 'no_such_clip.glb');
  let r = run(missing);
  check(r.status === 1 && r.stderr.includes(missing), `cli: a missing file: ${said(r)}`);
  const csv = path.join(options.clips, 'points.csv');
  r = run(csv);
  check(r.status === 1 && r.stderr.includes(csv), `cli: a .csv: ${said(r)}`);
  r = spawnSync(options.geomocap, ['view', clips.glb, '--no-browser'], { encoding: 'utf8', timeout: 10000, env: { ...process.env, GEOMOCAP_VIEWER_DIR: options.clips } });
  check(r.status === 1 && r.stderr.includes('index.html'), `cli: no viewer in GEOMOCAP_VIEWER_DIR: ${said(r)}`);
}

// ---- The page ------------------------------------------------------------------------------

const state = (page) => page.evaluate(() => window.viewerState);
const nextFrames = (page) => page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
async function scrub(page, seconds) {
  await page.$eval('#scrub', (el, t) => {
    el.value = String(t);
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, seconds);  // the pose is set at once, viewerState shows it; the pixels need a frame
}
async function setShown(page, id, shown) {
  if ((await page.isChecked(id)) !== shown) await page.click(id);
}

// Opens a page, watches it for errors, runs `open` (goto, pick a file...) and waits for the clip.
async function openViewer(browser, label, open) {
  const page = await browser.newPage({ viewport: VIEWPORT });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}: ${r.failure()?.errorText}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()} for ${r.url()}`); });
  const opened = Date.now();
  await open(page);
  await page.waitForFunction(() => window.viewerState?.loaded || window.viewerState?.error, null, { timeout: LOAD_TIMEOUT_MS });
  const s = await state(page);
  check(!s.error, `${label}: the viewer reports "${s.error}"`);
  log(`${label}: page open and clip shown in ${Date.now() - opened} ms`);
  return { page, problems };
}

async function checkPlayback(page, label, expectedFile, expectedFormat) {
  let s = await state(page);
  check(s.file === expectedFile && s.format === expectedFormat, `${label}: shows ${s.file} (${s.format}), expected ${expectedFile} (${expectedFormat})`);
  check(s.duration > 1 && s.frames >= 10 && Math.abs(s.fps - 8) < 0.01, `${label}: duration ${s.duration} s, ${s.frames} frames at ${s.fps} fps; the clip has 48 at 8`);
  check(s.playing, `${label}: not playing once loaded`);
  const height = s.bounds.max[1] - s.bounds.min[1];
  check(height > 1.4 && height < 2.2, `${label}: the clip's bounds are ${height.toFixed(3)} m tall (Y up, metres: about 1.75)`);
  check(Math.abs(s.bounds.min[1] - s.groundY) < 0.05 * height, `${label}: the clip's lowest point is ${s.bounds.min[1].toFixed(3)} m, the ground ${s.groundY}`);
  const probeNames = Object.keys(s.probes ?? {});
  check(['Head', 'LeftHand', 'RightHand', 'LeftFoot', 'RightFoot'].every((n) => probeNames.includes(n)), `${label}: probes ${probeNames.join(', ')}`);

  // Plays: from 0, time advances; paused, it holds.
  await scrub(page, 0);
  await page.waitForTimeout(800);
  s = await state(page);
  check(s.time > 0.1 && s.time < 1.5, `${label}: 0.8 s after scrubbing to 0 while playing, time is ${s.time.toFixed(3)} s`);
  await page.click('#play');
  const held = (await state(page)).time;
  await page.waitForTimeout(300);
  s = await state(page);
  check(!s.playing && s.time === held, `${label}: paused, time went from ${held} to ${s.time} (playing ${s.playing})`);
  check((await page.textContent('#play')) === 'Play', `${label}: the play button does not say Play when paused`);

  // Scrubs to a frame, and the readout says which.
  await scrub(page, 5 / s.fps);
  await nextFrames(page);
  s = await state(page);
  check(s.frame === 5, `${label}: scrubbed to 5 frames in, frame is ${s.frame}`);
  check((await page.textContent('#frame')).includes(`frame 6 / ${s.frames}`), `${label}: readout "${await page.textContent('#frame')}"`);
  await page.keyboard.press('ArrowRight');
  check((await state(page)).frame === 6, `${label}: the right arrow does not step to frame 6`);
  await page.selectOption('#speed', '2');
  check((await state(page)).speed === 2, `${label}: speed 2 not taken`);

  // Hands and feet move over the clip, and the head stays above the feet.
  const samples = [];
  for (let k = 0; k <= 8; k++) {
    await scrub(page, (k * s.duration) / 8);
    samples.push((await state(page)).probes);
  }
  let moved = 0;
  let movedName = '';
  for (const name of ['LeftHand', 'RightHand', 'LeftFoot', 'RightFoot']) {
    for (const p of samples) {
      const d = Math.hypot(...p[name].map((v, i) => v - samples[0][name][i]));
      if (d > moved) [moved, movedName] = [d, name];
    }
  }
  check(moved > 0.1, `${label}: no hand or foot moves more than ${moved.toFixed(3)} m over the clip`);
  const headAboveFoot = Math.min(...samples.map((p) => p.Head[1] - Math.min(p.LeftFoot[1], p.RightFoot[1])));
  check(headAboveFoot > 1.2, `${label}: in some pose the head is only ${headAboveFoot.toFixed(3)} m above the lower foot`);
  log(`${label}: plays; ${movedName} moves up to ${moved.toFixed(2)} m`);
}

// The pixels of a PNG as RGBA, decoded by the browser itself in a blank page.
async function analyse(analyser, bare, withGrid, background) {
  return analyser.evaluate(async ({ bare, withGrid, background, tolerance }) => {
    const decode = async (b64) => {
      const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const context = canvas.getContext('2d');
      context.drawImage(bitmap, 0, 0);
      return context.getImageData(0, 0, bitmap.width, bitmap.height);
    };
    const a = await decode(bare);
    const b = await decode(withGrid);
    const bg = [1, 3, 5].map((i) => parseInt(background.slice(i, i + 2), 16));
    const { width, height } = a;
    const margin = 2;  // the element's edge may catch a row of the page around it
    const figure = { x0: width, y0: height, x1: -1, y1: -1, count: 0 };
    const grid = { y0: height, y1: -1, count: 0 };
    for (let y = margin; y < height - margin; y++) {
      for (let x = margin; x < width - margin; x++) {
        const i = (y * width + x) * 4;
        const off = [0, 1, 2].some((c) => Math.abs(a.data[i + c] - bg[c]) > tolerance);
        if (off) {
          figure.count++;
          figure.x0 = Math.min(figure.x0, x); figure.x1 = Math.max(figure.x1, x);
          figure.y0 = Math.min(figure.y0, y); figure.y1 = Math.max(figure.y1, y);
        }
        if (!off && [0, 1, 2].some((c) => Math.abs(b.data[i + c] - a.data[i + c]) > tolerance)) {
          grid.count++;
          grid.y0 = Math.min(grid.y0, y); grid.y1 = Math.max(grid.y1, y);
        }
      }
    }
    const corner = [0, 1, 2].map((c) => a.data[(margin * width + margin) * 4 + c]);
    return { width, height, figure, grid, corner, background: bg };
  }, { bare: bare.toString('base64'), withGrid: withGrid.toString('base64'), background, tolerance: BACKGROUND_TOLERANCE });
}

async function checkPixels(page, analyser, label) {
  const s = await state(page);
  if (s.playing) await page.click('#play');
  await scrub(page, 0);
  await setShown(page, '#show-axes', false);
  await setShown(page, '#show-grid', false);
  await nextFrames(page);
  const bare = await page.locator('#view').screenshot();
  await setShown(page, '#show-grid', true);
  await nextFrames(page);
  const withGrid = await page.locator('#view').screenshot();
  await setShown(page, '#show-axes', true);
  const r = await analyse(analyser, bare, withGrid, s.background);
  const f = r.figure;
  const w = f.x1 - f.x0 + 1;
  const h = f.y1 - f.y0 + 1;
  log(`${label}: figure ${w}x${h} px at (${f.x0},${f.y0}) in ${r.width}x${r.height}, ${f.count} px; grid rows ${r.grid.y0}-${r.grid.y1}`);
  check(r.corner.every((v, c) => Math.abs(v - r.background[c]) <= 3), `${label}: the corner pixel ${r.corner} is not the background ${r.background}`);
  if (!check(f.count > 0.005 * r.width * r.height, `${label}: only ${f.count} pixels differ from the background`)) return;
  check(h >= MIN_ASPECT * w, `${label}: the figure's pixels are ${w} wide and ${h} tall: not upright`);
  check(h > 0.4 * r.height, `${label}: the figure is only ${h} of ${r.height} pixels tall: not framed`);
  check(f.x0 > 3 && f.y0 > 3 && f.x1 < r.width - 4 && f.y1 < r.height - 4, `${label}: the figure touches the edge of the view: not framed`);
  if (!check(r.grid.count > 0.01 * r.width * r.height, `${label}: showing the grid adds only ${r.grid.count} pixels`)) return;
  check(f.y1 >= r.grid.y0 && f.y1 <= r.grid.y1, `${label}: the figure's bottom row ${f.y1} is not on the grid (rows ${r.grid.y0}-${r.grid.y1})`);
  check(f.y0 < r.grid.y0, `${label}: the figure does not rise above the grid's far edge (rows ${f.y0} vs ${r.grid.y0})`);
}

function reportProblems(label, problems) {
  for (const p of problems) check(false, `${label}: ${p}`);
}

// ---- The cases -----------------------------------------------------------------------------

checkCliErrors();
const browser = await chromium.launch({
  executablePath: chromiumPath,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-dev-shm-usage'],
});
try {
  const analyser = await browser.newPage();
  const served = async (label, clip, format, extra) => {
    const server = startServer(clip);
    try {
      const url = await server.url;
      check(/^http:\/\/127\.0\.0\.1:\d+\/\?file=\/clip\//.test(url), `${label}: printed URL ${url}`);
      if (extra?.server) await checkServer(url, clip);
      const { page, problems } = await openViewer(browser, label, (p) => p.goto(url));
      await checkPlayback(page, label, path.basename(clip), format);
      if (extra?.pixels !== false) await checkPixels(page, analyser, label);
      if (extra?.screenshot) {
        await page.selectOption('#speed', '1');
        await scrub(page, 2.5);
        await nextFrames(page);
        await page.screenshot({ path: extra.screenshot });
        log(`${label}: screenshot in ${extra.screenshot} (${statSync(extra.screenshot).size} bytes)`);
      }
      reportProblems(label, problems);
      await page.close();
    } finally {
      await stopServer(server, label);
    }
  };
  await served('served glb', clips.glb, 'glb', { server: true, screenshot: options.screenshot });
  await served('served gltf', clips.gltf, 'gltf', { pixels: false });  // the GLB's clip, split
  await served('served bvh', clips.bvh, 'bvh');

  const indexUrl = pathToFileURL(path.join(viewerDir, 'index.html')).href;
  let label = 'file:// glb picked';
  let { page, problems } = await openViewer(browser, label, async (p) => {
    await p.goto(indexUrl);
    check(await p.isVisible('#drop'), `${label}: no drop prompt without a clip`);
    await p.setInputFiles('#file', clips.glb);
  });
  await checkPlayback(page, label, 'clip.glb', 'glb');
  await checkPixels(page, analyser, label);
  reportProblems(label, problems);
  await page.close();

  // A .gltf picked with its .bin: the page resolves the buffer's URI to the picked file.
  label = 'file:// gltf and bin picked';
  ({ page, problems } = await openViewer(browser, label, async (p) => {
    await p.goto(indexUrl);
    await p.setInputFiles('#file', [clips.gltf, clips.gltf.replace(/\.gltf$/, '.bin')]);
  }));
  const split = await state(page);
  check(split.file === 'clip_split.gltf' && split.frames === 48 && split.probes?.LeftHand, `${label}: shows ${split.file}, ${split.frames} frames`);
  reportProblems(label, problems);
  await page.close();

  label = 'file:// bvh dropped';
  ({ page, problems } = await openViewer(browser, label, async (p) => {
    await p.goto(indexUrl);
    await p.evaluate((text) => {
      const transfer = new DataTransfer();
      transfer.items.add(new File([text], 'clip.bvh', { type: 'text/plain' }));
      document.getElementById('stage').dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
    }, readFileSync(clips.bvh, 'utf8'));
  }));
  await checkPlayback(page, label, 'clip.bvh', 'bvh');
  await checkPixels(page, analyser, label);
  reportProblems(label, problems);
  await page.close();
} catch (err) {
  failures.push(`stopped by: ${err.stack ?? err}`);
} finally {
  await browser.close();
}

console.log(`viewer test: ${((Date.now() - started) / 1000).toFixed(1)} s`);
if (failures.length > 0) {
  for (const f of failures) console.error(`FAIL ${f}`);
  process.exit(EXIT_FAIL);
}
console.log('viewer test: all checks pass');
