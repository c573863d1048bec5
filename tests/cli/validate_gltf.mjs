// node validate_gltf.mjs NODE_MODULES FILE...: the Khronos glTF-Validator (npm gltf-validator,
// test-only, installed by .ci/run into build/npmtools) on each file; one line each,
// "FILE: E errors, W warnings [CODE ...]", and exit code 1 when any file has an error.
import fs from "fs";
import path from "path";
import { createRequire } from "module";

const [modules, ...files] = process.argv.slice(2);
const require = createRequire(path.join(path.resolve(modules), "noop.js"));
const validator = require("gltf-validator");
let failed = false;
for (const file of files) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))))),
  });
  const codes = [...new Set(report.issues.messages.filter((m) => m.severity === 0).map((m) => m.code))];
  console.log(`${file}: ${report.issues.numErrors} errors, ${report.issues.numWarnings} warnings` +
              (codes.length ? " [" + codes.join(" ") + "]" : ""));
  if (report.issues.numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
