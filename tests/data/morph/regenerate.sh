#!/usr/bin/env bash
# Remakes the morphing test files in this folder and three.js's poses of them:
#   bash tests/data/morph/regenerate.sh BUILD_DIR
# BUILD_DIR is a configured build with SKINRAY_BUILD_TESTS=ON (its builtin_gltf tool is built
# here). Needs Node.js and npm; the pinned three (and gltf-validator, to check the files) are
# installed into BUILD_DIR/npmtools.
#   bulge.gltf            the built-in bulge at resolution 16: skinned, one target driven by the
#                         "bend" clip's weights channel
#   bulge_unskinned.gltf  the same mesh without skin on a plain node, with a second target "lean"
#                         (builtin_gltf --unskinned --lean): morph-only, two targets blending
#   tests/reference/threejs_morph.{json,f32}  tests/reference/threejs_morph_reference.mjs
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
build="$(cd "${1:?usage: regenerate.sh BUILD_DIR}" && pwd)"
tools="$build/npmtools"
mkdir -p "$tools"
(cd "$tools" && npm install --no-audit --no-fund --silent three@0.188.0 gltf-validator@2.0.0-dev.3.10)
cmake --build "$build" --target builtin_gltf
builtin_gltf="$build/tests/data/compressed/builtin_gltf"
"$builtin_gltf" bulge 16 "$here/bulge.gltf"
"$builtin_gltf" --unskinned --lean bulge 16 "$here/bulge_unskinned.gltf"
# Errors fail the script; the warnings (JOINTS_0 naming a joint of weight 0, as every built-in's
# second influence does at the shoulder's end) and infos (no bufferView targets) are expected.
(cd "$tools" && node --input-type=module -e '
  import fs from "node:fs";
  import validator from "gltf-validator";
  for (const file of process.argv.slice(1)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)));
    const { numErrors, numWarnings } = report.issues;
    console.log(`${file}: gltf-validator ${numErrors} errors, ${numWarnings} warnings`);
    if (numErrors) process.exit(1);
  }' "$here/bulge.gltf" "$here/bulge_unskinned.gltf")
node "$repo/tests/reference/threejs_morph_reference.mjs" "$tools"
