// Runs the Khronos glTF validator (npm gltf-validator, pinned in scripts/setup.sh) on one
// .glb or .gltf file, its external buffers read from beside it, and prints the report's
// JSON. Usage: node gltf_validate.mjs VALIDATOR_PACKAGE_DIR FILE
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, resolve } from 'node:path';

const [validatorDir, file] = process.argv.slice(2);
const validator = createRequire(import.meta.url)(resolve(validatorDir));
const folder = dirname(resolve(file));
const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
  uri: file,
  maxIssues: 0,
  externalResourceFunction: (uri) => Promise.resolve(new Uint8Array(readFileSync(resolve(folder, decodeURIComponent(uri))))),
});
process.stdout.write(JSON.stringify(report));
