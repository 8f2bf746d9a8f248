// The Khronos glTF validator (npm gltf-validator) on one .gltf or .glb, which must stand alone: a reference to
// any external file is reported as an error.
//   ANIMZ_NODE_MODULES=DIR node validate.mjs FILE
// Prints one line of JSON: {"errors", "warnings", "infos", "hints", "messages": [{code, severity, pointer,
// message}] (the first 20)}. Exits 1 with a message on stderr when the validator cannot run.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join } from 'node:path';

const [file] = process.argv.slice(2);
try {
  const validator = createRequire(join(process.env.ANIMZ_NODE_MODULES, 'noop.js'))('gltf-validator');
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
    uri: file,
    maxIssues: 1000,
    externalResourceFunction: (uri) => Promise.reject(new Error(`the file refers to an external resource: ${uri}`)),
  });
  const i = report.issues;
  console.log(JSON.stringify({ errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos, hints: i.numHints,
    messages: i.messages.slice(0, 20) }));
} catch (e) {
  console.error(`validate.mjs: ${file}: ${e.message || e}`);
  process.exit(1);
}
