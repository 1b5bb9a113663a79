// `geomocap view`'s server under hostile requests, without a browser (node only):
// - a .gltf is served with the files it names and nothing else: a sibling it does not name is
//   404, and so is a name it does list that is a symbolic link out of its folder (before, the
//   server followed links out of the folder and served any sibling);
// - slow clients cannot starve the others: 300 connections that trickle their request head a
//   byte at a time, while 20 normal requests must all be answered at once (before, 70 slow
//   connections made 14 of 20 normal requests fail); and a trickling connection is dropped at
//   its head deadline, which its bytes do not extend.
// Usage: node tests/viewer/server_test.mjs --geomocap BIN --clips DIR (the viewer_clip fixture's).
import { spawn } from 'node:child_process';
import { copyFileSync, existsSync, mkdtempSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';

const usage = 'usage: node tests/viewer/server_test.mjs --geomocap BIN --clips DIR';
const options = {};
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i += 2) {
  if (!['--geomocap', '--clips'].includes(argv[i]) || argv[i + 1] === undefined) { console.error(usage); process.exit(2); }
  options[argv[i].slice(2)] = argv[i + 1];
}
if (!options.geomocap || !options.clips) { console.error(usage); process.exit(2); }

const failures = [];
const check = (condition, message) => { if (!condition) failures.push(message); return condition; };
const started = Date.now();
const log = (text) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)} s] ${text}`);
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// The split clip in a folder of its own, with a file it does not name, a secret outside the
// folder, and an image entry that is a link to that secret.
const dir = mkdtempSync(path.join(os.tmpdir(), 'geomocap-view-'));
const outside = mkdtempSync(path.join(os.tmpdir(), 'geomocap-view-outside-'));
process.on('exit', () => { rmSync(dir, { recursive: true, force: true }); rmSync(outside, { recursive: true, force: true }); });
copyFileSync(path.join(options.clips, 'clip_split.bin'), path.join(dir, 'clip_split.bin'));
const gltf = JSON.parse(readFileSync(path.join(options.clips, 'clip_split.gltf'), 'utf8'));
gltf.images = [...(gltf.images ?? []), { uri: 'skin.png' }, { uri: 'sub%20dir/named.png' }];
writeFileSync(path.join(dir, 'clip_split.gltf'), JSON.stringify(gltf));
writeFileSync(path.join(outside, 'secret.txt'), 'not for the browser\n');
symlinkSync(path.join(outside, 'secret.txt'), path.join(dir, 'skin.png'));
writeFileSync(path.join(dir, 'notes.txt'), 'beside the clip, not named by it\n');
await import('node:fs').then((fs) => fs.mkdirSync(path.join(dir, 'sub dir')));
writeFileSync(path.join(dir, 'sub dir', 'named.png'), 'a named image in a sub-folder\n');

const child = spawn(options.geomocap, ['view', path.join(dir, 'clip_split.gltf'), '--no-browser', '--port', '0', '--quiet'], { stdio: ['ignore', 'pipe', 'pipe'] });
process.on('exit', () => child.kill('SIGKILL'));
let stderr = '';
child.stderr.on('data', (d) => { stderr += d; });
const exited = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
const url = await new Promise((resolve, reject) => {
  let stdout = '';
  child.stdout.on('data', (d) => {
    stdout += d;
    if (stdout.includes('\n')) resolve(stdout.slice(0, stdout.indexOf('\n')));
  });
  exited.then(({ code }) => reject(new Error(`geomocap view exited with ${code}: ${stderr}`)));
  setTimeout(() => reject(new Error('geomocap view printed no URL within 10 s')), 10000);
});
const port = Number(new URL(url).port);

// One request on its own connection; the status, or 0 when the connection failed.
function get(target, timeoutMs = 5000) {
  return new Promise((resolve) => {
    const socket = net.connect(port, '127.0.0.1');
    const chunks = [];
    const timer = setTimeout(() => { socket.destroy(); resolve({ status: 0, ms: timeoutMs }); }, timeoutMs);
    const t0 = Date.now();
    socket.on('data', (d) => chunks.push(d));
    socket.on('end', () => {
      clearTimeout(timer);
      const head = Buffer.concat(chunks).toString('latin1');
      resolve({ status: Number(head.split(' ')[1]), ms: Date.now() - t0, body: head.slice(head.indexOf('\r\n\r\n') + 4) });
    });
    socket.on('error', () => { clearTimeout(timer); resolve({ status: 0, ms: Date.now() - t0 }); });
    socket.write(`GET ${target} HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nConnection: close\r\n\r\n`);
  });
}

// What a .gltf names, and only that, inside its folder.
for (const [target, status] of [['/clip/clip_split.gltf', 200], ['/clip/clip_split.bin', 200], ['/clip/sub%20dir/named.png', 200],
  ['/clip/notes.txt', 404], ['/clip/skin.png', 404], ['/clip/..%2F' + path.basename(outside) + '%2Fsecret.txt', 404]]) {
  const r = await get(target);
  check(r.status === status, `confinement: GET ${target}: ${r.status}, expected ${status}`);
  if (r.body !== undefined) check(!r.body.includes('not for the browser'), `confinement: GET ${target} served the secret`);
}
log('confinement checked');

// Slow clients: 300 connections trickling their heads, then 20 normal requests.
const slow = [];
let slowClosed = 0;
const closedAt = [];
for (let k = 0; k < 300; ++k) {
  const s = net.connect(port, '127.0.0.1');
  s.on('error', () => {});
  s.on('close', () => { ++slowClosed; closedAt.push(Date.now()); });
  slow.push(s);
}
const head = `GET / HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nX-Slow: `;
let sent = 0;
const drip = setInterval(() => {
  for (const s of slow) if (!s.destroyed) s.write(sent < head.length ? head[sent] : 'a');
  ++sent;
}, 200);
const slowStart = Date.now();
await sleep(500);
const normal = await Promise.all(Array.from({ length: 20 }, () => get('/', 3000)));
const served = normal.filter((r) => r.status === 200).length;
const slowest = Math.max(...normal.map((r) => r.ms));
check(served === 20, `slow clients: ${served} of 20 normal requests answered while 300 connections trickled`);
check(slowest < 2000, `slow clients: the slowest normal request took ${slowest} ms`);
log(`slow clients: 20 normal requests answered in at most ${slowest} ms beside 300 trickling connections`);
// Every trickling connection dropped by its head deadline (5 s), bytes or not.
while (slowClosed < slow.length && Date.now() - slowStart < 9000) await sleep(100);
clearInterval(drip);
check(slowClosed === slow.length, `slow clients: ${slow.length - slowClosed} of ${slow.length} trickling connections still open after 9 s`);
if (closedAt.length) log(`slow clients: the last trickling connection dropped ${((Math.max(...closedAt) - slowStart) / 1000).toFixed(1)} s after it began`);
for (const s of slow) s.destroy();
const after = await get('/');
check(after.status === 200, `slow clients: after them, GET / gives ${after.status}`);

child.kill('SIGTERM');
const result = await Promise.race([exited, sleep(5000).then(() => null)]);
check(result !== null && result.code === 0, `geomocap view did not stop cleanly on SIGTERM: ${JSON.stringify(result)} ${stderr}`);
if (!existsSync(path.join(outside, 'secret.txt'))) failures.push('the secret outside the folder is gone');

if (failures.length) {
  for (const f of failures) console.error(`FAIL: ${f}`);
  process.exit(1);
}
log('all server checks passed');
