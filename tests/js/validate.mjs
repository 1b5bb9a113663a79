#!/usr/bin/env node
// Runs the Khronos glTF-Validator on geomocap's exports.
//   node tests/js/validate.mjs FILE...          validate the given .gltf/.glb files
//   node tests/js/validate.mjs --manifest DIR   validate every file DIR/manifest.tsv lists
// A warning fails like an error: readers differ in what they do with the
// constructs the validator warns about, and our files should give them no choice.
// Exit: 0 clean, 1 an error or warning, 2 usage or unreadable file, 77 packages not installed.

import path from 'node:path';
import { readFile } from 'node:fs/promises';
import { EXIT_FAIL, EXIT_USAGE, die, importPinned, readFileOrDie, readManifest } from './common.mjs';

const usage = 'usage: node tests/js/validate.mjs FILE... | --manifest DIR';
const args = process.argv.slice(2);
let files;
if (args[0] === '--manifest') {
  if (args.length !== 2) die(EXIT_USAGE, usage);
  files = readManifest(args[1]).map((entry) => entry.file);
} else {
  if (args.length === 0 || args.some((a) => a.startsWith('-'))) die(EXIT_USAGE, usage);
  files = args;
}

const validator = await importPinned('gltf-validator');
const severityNames = ['error', 'warning', 'info', 'hint'];

let failed = false;
for (const file of files) {
  const bytes = readFileOrDie(file);
  let report;
  try {
    report = await validator.validateBytes(new Uint8Array(bytes), {
      uri: path.basename(file),
      maxIssues: 0,
      writeTimestamp: false,
      // Without this the validator would skip a .gltf's .bin and so its accessors' data.
      externalResourceFunction: (uri) =>
        readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((data) => new Uint8Array(data)),
    });
  } catch (err) {
    // It refuses only what it cannot recognise as glTF or GLB at all.
    console.log(`${path.basename(file)}: refused by the validator: ${err}`);
    failed = true;
    continue;
  }

  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  console.log(`${path.basename(file)}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints`);
  // Infos and hints are listed but do not fail: legal glTF, yet worth a look (an empty node, an unused object).
  for (const m of messages) {
    console.log(`  ${severityNames[m.severity]} ${m.code} at ${m.pointer ?? '(file)'}: ${m.message}`);
  }
  if (numErrors > 0 || numWarnings > 0) failed = true;
}
process.exit(failed ? EXIT_FAIL : 0);
