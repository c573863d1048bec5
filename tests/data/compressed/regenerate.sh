#!/usr/bin/env bash
# Remakes the Draco-compressed variants of built-in characters in this folder:
#   bash tests/data/compressed/regenerate.sh BUILD_DIR
# BUILD_DIR is a configured build with SKINRAY_BUILD_TESTS=ON (its builtin_gltf tool is built
# here). Needs Node.js and npm; the pinned gltf-transform is installed into BUILD_DIR/npmtools.
#   NAME.gltf         the built-in NAME at resolution 16, as builtin_gltf writes it (the original)
#   NAME.draco.glb    gltf-transform's draco of it: edgebreaker (arm) or sequential (twist), with
#                     its default quantization: POSITION 14 bits, NORMAL 10, generic 12 (WEIGHTS)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "${1:?usage: regenerate.sh BUILD_DIR}" && pwd)"
gltf_transform_version=4.5.1
tools="$build/npmtools"
if [ ! -x "$tools/node_modules/.bin/gltf-transform" ]; then
  mkdir -p "$tools"
  (cd "$tools" && npm install --no-audit --no-fund --silent "@gltf-transform/cli@$gltf_transform_version")
fi
gltf_transform="$tools/node_modules/.bin/gltf-transform"
cmake --build "$build" --target builtin_gltf
"$build/tests/data/compressed/builtin_gltf" arm 16 "$here/arm.gltf"
"$build/tests/data/compressed/builtin_gltf" twist 16 "$here/twist.gltf"
"$gltf_transform" draco "$here/arm.gltf" "$here/arm.draco.glb" --method edgebreaker
"$gltf_transform" draco "$here/twist.gltf" "$here/twist.draco.glb" --method sequential
