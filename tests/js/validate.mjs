#!/usr/bin/env node
// Runs the Khronos glTF-Validator on geomocap's exports.
//   node tests/js/validate.mjs FILE...          validate the given .gltf/.glb files
//   node tests/js/validate.mjs --manifest DIR   validate every file DIR/manifest.tsv lists
// A warning fails like an error: readers differ in what they do with the
// constructs the validator warns about, and our files should give them no choice.
// A manifest entry with a baseline (an avatar we added an animation to) may have the
// baseline's own errors and warnings, code for code, and no more.
// Exit: 0 clean, 1 an error or warning, 2 usage or unreadable file, 77 packages not installed.

import path from 'node:path';
import { readFile } from 'node:fs/promises';
import { EXIT_FAIL, EXIT_USAGE, die, importPinned, readFileOrDie, readManifest } from './common.mjs';

const usage = 'usage: node tests/js/validate.mjs FILE... | --manifest DIR';
const args = process.argv.slice(2);
let entries;
if (args[0] === '--manifest') {
  if (args.length !== 2) die(EXIT_USAGE, usage);
  entries = readManifest(args[1]);
} else {
  if (args.length === 0 || args.some((a) => a.startsWith('-'))) die(EXIT_USAGE, usage);
  entries = args.map((file) => ({ file, baseline: null }));
}

const validator = await importPinned('gltf-validator');
const severityNames = ['error', 'warning', 'info', 'hint'];

async function validate(file) {
  const bytes = readFileOrDie(file);
  return validator.validateBytes(new Uint8Array(bytes), {
    uri: path.basename(file),
    maxIssues: 0,
    writeTimestamp: false,
    // Without this the validator would skip a .gltf's .bin and so its accessors' data.
    externalResourceFunction: (uri) =>
      readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((data) => new Uint8Array(data)),
  });
}

// Errors and warnings by code.
function serious(report) {
  const counts = new Map();
  for (const m of report.issues.messages) {
    if (m.severity <= 1) counts.set(m.code, (counts.get(m.code) ?? 0) + 1);
  }
  return counts;
}

let failed = false;
for (const { file, baseline } of entries) {
  let report;
  try {
    report = await validate(file);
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
  if (baseline === null) {
    if (numErrors > 0 || numWarnings > 0) failed = true;
    continue;
  }
  const own = serious(await validate(baseline));
  for (const [code, count] of serious(report)) {
    const allowed = own.get(code) ?? 0;
    if (count > allowed) {
      console.log(`  ${code}: ${count} here, ${allowed} in ${path.basename(baseline)}: added by us`);
      failed = true;
    }
  }
  console.log(`  (${path.basename(baseline)}'s own issues allowed: ${[...own.values()].reduce((a, b) => a + b, 0)})`);
}
process.exit(failed ? EXIT_FAIL : 0);
