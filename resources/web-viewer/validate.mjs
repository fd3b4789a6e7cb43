// node validate.mjs ASSET: the Khronos glTF-Validator's report on an asset, as one JSON line
// (errors, warnings, infos, hints and every message); exit 1 when it has errors or warnings.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.mjs ASSET.glb|ASSET.gltf');
  process.exit(2);
}
const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
  uri: path.basename(file),
  maxIssues: 1000,
  externalResourceFunction: () => Promise.reject(new Error('assets are self-contained')),
});
const issues = report.issues;
const severities = ['error', 'warning', 'info', 'hint'];
console.log(JSON.stringify({
  errors: issues.numErrors,
  warnings: issues.numWarnings,
  infos: issues.numInfos,
  hints: issues.numHints,
  messages: issues.messages.map((m) => `${severities[m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`),
}));
process.exit(issues.numErrors + issues.numWarnings > 0 ? 1 : 0);
