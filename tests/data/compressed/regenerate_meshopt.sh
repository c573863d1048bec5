#!/usr/bin/env bash
# Regenerates the meshopt_*.glb variants of built-in characters (EXT_meshopt_compression with
# KHR_mesh_quantization, vertex codec version 0: what Debian's meshoptimizer 0.18 decodes),
# read by tests/scenes/gltf_meshopt_test.cpp. Usage, from the repository root, with a build
# configured build folder (its test-only tool builtin_gltf, as regenerate.sh uses it, is built):
#   bash tests/data/compressed/regenerate_meshopt.sh BUILD_DIR
# The npm tools are installed, pinned, into a scratch folder outside the repository.
set -euo pipefail
build=$(realpath "${1:?usage: regenerate_meshopt.sh BUILD_DIR}")
here=$(cd "$(dirname "$0")" && pwd)
tools=${MESHOPT_NPM_TOOLS:-/tmp/skinray-meshopt-npm}
mkdir -p "$tools"
(cd "$tools" && npm install --no-audit --no-fund gltfpack@1.3.0 @gltf-transform/cli@4.5.1 >/dev/null)
cmake --build "$build" --target builtin_gltf
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for name in arm arms; do
  "$build/tests/data/compressed/builtin_gltf" "$name" 16 "$scratch/$name.gltf"
done
# gltfpack: -cc compresses with the OCTAHEDRAL, QUATERNION and EXPONENTIAL filters (vertex codec
# version 0; -cz would write KHR_meshopt_compression with version 1); -af 0 keeps the animation's
# own keys; -kn keeps the joints' names.
for name in arm arms; do
  "$tools/node_modules/.bin/gltfpack" -cc -af 0 -kn -i "$scratch/$name.gltf" \
    -o "$here/meshopt_${name}_gltfpack.glb" >/dev/null
done
# gltf-transform: quantize (KHR_mesh_quantization), then its meshopt encoder (version 0).
"$tools/node_modules/.bin/gltf-transform" meshopt "$scratch/arm.gltf" \
  "$here/meshopt_arm_gltf_transform.glb" >/dev/null
ls -l "$here"/meshopt_*.glb
