// Shared by the glTF checks: exit codes, the sample manifest, and loading the
// pinned npm packages so that a machine without them skips instead of failing.

import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';

// ctest reads 77 as SKIP (SKIP_RETURN_CODE); 2 marks a broken invocation or
// environment, which must not be mistaken for a verdict on the files.
export const EXIT_FAIL = 1;
export const EXIT_USAGE = 2;
const EXIT_SKIP = 77;

export function die(code, message) {
  console.error(message);
  process.exit(code);
}

const here = new URL('.', import.meta.url);
const pinned = JSON.parse(readFileSync(new URL('package.json', here), 'utf8')).dependencies;

// Imported dynamically: a static import of a missing package would kill the
// process before it could say SKIP. Only a package absent from this folder's
// node_modules skips; one that is present but broken, or of another version
// than package.json pins (validator messages change between versions), is an error.
export async function importPinned(pkg, subpath = '') {
  const manifestUrl = new URL(`node_modules/${pkg}/package.json`, here);
  if (!existsSync(manifestUrl)) {
    console.log(`SKIP: ${pkg} not installed in tests/js/node_modules: run scripts/setup.sh`);
    process.exit(EXIT_SKIP);
  }
  const installed = JSON.parse(readFileSync(manifestUrl, 'utf8')).version;
  if (installed !== pinned[pkg]) {
    die(EXIT_USAGE, `${pkg} ${installed} installed but package.json pins ${pinned[pkg]}: run scripts/setup.sh`);
  }
  return import(pkg + subpath);
}

export function readFileOrDie(file) {
  try {
    return readFileSync(file);
  } catch (err) {
    die(EXIT_USAGE, `cannot read ${file}: ${err.message}`);
  }
}

// DIR/manifest.tsv: `file<TAB>positions.csv<TAB>tolerance_m[<TAB>baseline]` per line, paths
// relative to DIR. A baseline is the file the entry was made from (an avatar with an animation
// added): its own validator issues are allowed, no more.
export function readManifest(dir) {
  const manifestPath = path.join(dir, 'manifest.tsv');
  const entries = readFileOrDie(manifestPath).toString('utf8').split('\n')
    .map((line, i) => ({ line: line.trimEnd(), lineNo: i + 1 }))
    .filter(({ line }) => line !== '')
    .map(({ line, lineNo }) => {
      const fields = line.split('\t');
      const tolerance = Number(fields[2]);
      if ((fields.length !== 3 && fields.length !== 4) || !(tolerance > 0)) {
        die(EXIT_USAGE, `${manifestPath}:${lineNo}: expected file<TAB>positions.csv<TAB>tolerance_m[<TAB>baseline], got "${line}"`);
      }
      return {
        file: path.join(dir, fields[0]),
        positions: path.join(dir, fields[1]),
        tolerance,
        baseline: fields.length === 4 ? path.resolve(dir, fields[3]) : null,
      };
    });
  if (entries.length === 0) die(EXIT_USAGE, `${manifestPath} lists no files`);
  return entries;
}
