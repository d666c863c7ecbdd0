#!/usr/bin/env node
// Validates glTF/GLB files with the Khronos glTF Validator (npm package gltf-validator).
//   node tools/gltf_validate.js MODULE_DIR FILE...
// MODULE_DIR holds node_modules/gltf-validator (tools/gltf_validate.sh installs it there).
// Prints one line per issue (severity, code, JSON pointer, message) and a summary per file;
// exits 0 when every file has no error and no warning, 1 otherwise, 2 on bad usage. Infos and
// hints are printed but do not fail.
'use strict';
const fs = require('fs');
const path = require('path');

const SEVERITY = ['error', 'warning', 'info', 'hint'];

function loadValidator(moduleDir) {
  return require(path.resolve(moduleDir, 'node_modules', 'gltf-validator'));
}

// External resources (a .gltf's buffers or images) are read beside the file, never above it.
function resourceReader(file) {
  const folder = path.dirname(path.resolve(file));
  return (uri) => new Promise((resolve, reject) => {
    const target = path.resolve(folder, decodeURIComponent(uri));
    if (!target.startsWith(folder + path.sep)) return reject(`${uri}: outside ${folder}`);
    fs.readFile(target, (error, data) => (error ? reject(error.toString()) : resolve(new Uint8Array(data))));
  });
}

async function validateFile(validator, file) {
  let bytes;
  try {
    bytes = new Uint8Array(fs.readFileSync(file));
  } catch (error) {
    console.log(`${file}: cannot read (${error.message})`);
    return false;
  }
  let report;
  try {
    report = await validator.validateBytes(bytes, {
      uri: path.basename(file), maxIssues: 0, writeTimestamp: false, externalResourceFunction: resourceReader(file),
    });
  } catch (error) {
    console.log(`${file}: the validator refused it (${error})`);
    return false;
  }
  const issues = report.issues;
  for (const m of issues.messages)
    console.log(`${file}: ${SEVERITY[m.severity] || m.severity} ${m.code} ${m.pointer || m.offset || ''}: ${m.message}`);
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ${issues.numInfos} infos, ` +
              `${issues.numHints} hints (glTF Validator ${report.validatorVersion})`);
  return issues.numErrors === 0 && issues.numWarnings === 0;
}

async function main(argv) {
  if (argv.length < 2) {
    console.error('usage: gltf_validate.js MODULE_DIR FILE...');
    return 2;
  }
  const validator = loadValidator(argv[0]);
  let ok = true;
  for (const file of argv.slice(1)) ok = (await validateFile(validator, file)) && ok;
  return ok ? 0 : 1;
}

main(process.argv.slice(2)).then((code) => process.exit(code), (error) => {
  console.error(`gltf_validate.js: ${error.stack || error}`);
  process.exit(2);
});
