#!/usr/bin/env node
// Bundles viewer.js (the clip viewer) and live.js (the live page) with the parts of three.js
// they import into viewer.bundle.js and live.bundle.js: each one classic,
// minified script, so that index.html works opened as a file (Chromium loads no ES modules from
// file://) and `geomocap view` needs no node. three.js and esbuild are the versions
// tests/js/package.json pins (scripts/setup.sh installs them); the bundle is committed, and
// --check (a ctest) rebuilds it in memory and fails when it differs from the committed one.
//   node examples/viewer/build.mjs            (or: cd tests/js && npm run build-viewer)
//   node examples/viewer/build.mjs --check
// Exit: 0 built / up to date, 1 stale, 2 usage or build error, 77 packages not installed.

import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const jsDir = path.resolve(here, '../../tests/js');
const entries = [['viewer.js', 'viewer.bundle.js', 'clip viewer'], ['live.js', 'live.bundle.js', 'live page']];

const args = process.argv.slice(2);
if (args.length > 1 || (args.length === 1 && args[0] !== '--check')) {
  console.error('usage: node examples/viewer/build.mjs [--check]');
  process.exit(2);
}
const check = args.length === 1;

// Only a package absent from tests/js/node_modules skips; another version than the pinned one
// would build another bundle, which is an error.
const pinned = JSON.parse(readFileSync(path.join(jsDir, 'package.json'), 'utf8')).dependencies;
for (const pkg of ['esbuild', 'three']) {
  const manifest = path.join(jsDir, 'node_modules', pkg, 'package.json');
  if (!existsSync(manifest)) {
    console.log(`SKIP: ${pkg} not installed in tests/js/node_modules: run scripts/setup.sh`);
    process.exit(77);
  }
  const installed = JSON.parse(readFileSync(manifest, 'utf8')).version;
  if (installed !== pinned[pkg]) {
    console.error(`${pkg} ${installed} installed but tests/js/package.json pins ${pinned[pkg]}: run scripts/setup.sh`);
    process.exit(2);
  }
}
const esbuild = createRequire(path.join(jsDir, 'package.json'))('esbuild');

let stale = false;
for (const [source, bundle, what] of entries) {
  const bundlePath = path.join(here, bundle);
  let result;
  try {
    result = await esbuild.build({
      entryPoints: [path.join(here, source)],
      absWorkingDir: here,
      nodePaths: [path.join(jsDir, 'node_modules')],
      bundle: true,
      format: 'iife',
      target: 'es2022',
      minify: true,
      legalComments: 'eof',
      charset: 'utf8',
      banner: {
        js: `// geomocap ${what}: ${source} bundled with three.js ${pinned.three} (MIT licence: LICENSE-three.txt) ` +
          `by build.mjs (esbuild ${pinned.esbuild}). Generated: edit ${source} and run node build.mjs.`,
      },
      write: false,
      logLevel: 'silent',
    });
  } catch (err) {
    console.error(`build of ${source} failed: ${err.message}`);
    process.exit(2);
  }
  for (const warning of result.warnings) console.error(`warning: ${warning.text}`);
  const built = Buffer.from(result.outputFiles[0].contents);

  if (check) {
    const committed = existsSync(bundlePath) ? readFileSync(bundlePath) : Buffer.alloc(0);
    if (!built.equals(committed)) {
      console.error(`${bundlePath} is stale (${committed.length} bytes, a rebuild gives ${built.length}): run node examples/viewer/build.mjs and commit it`);
      stale = true;
    } else {
      console.log(`${bundle} is up to date (${built.length} bytes)`);
    }
  } else {
    writeFileSync(bundlePath, built);
    console.log(`wrote ${bundlePath} (${built.length} bytes)`);
  }
}
if (stale) process.exit(1);
