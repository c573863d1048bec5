// Expected MikkTSpace tangents of the shared character CesiumMan (its one primitive, every
// triangle corner in index order), from the reference code, for the loader's test on a real
// character. Regenerate with
//
//   d=$(mktemp -d) && npm install --prefix "$d" mikktspace@1.1.1 &&
//     NODE_PATH="$d/node_modules" node tests/reference/mikktspace_cesium_man.js \
//     ../shared/models/CesiumMan.glb tests/reference/mikktspace_cesium_man.f32
//
// Output: 4 little-endian float32 per corner (x, y, z, w), w negated for glTF's UV convention
// (as in mikktspace_tangents.js). Only the tangents are stored, not the model.
'use strict';
const fs = require('fs');
const { generateTangents } = require('mikktspace');

const [input, output] = process.argv.slice(2);
const glb = fs.readFileSync(input);
if (glb.readUInt32LE(0) !== 0x46546c67) throw new Error(input + ': not a .glb');
const jsonLength = glb.readUInt32LE(12);
const json = JSON.parse(glb.toString('utf8', 20, 20 + jsonLength));
const bin = glb.subarray(20 + jsonLength + 8);

const components = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
const readers = {
  5121: [1, (b, o) => b.readUInt8(o)],
  5123: [2, (b, o) => b.readUInt16LE(o)],
  5125: [4, (b, o) => b.readUInt32LE(o)],
  5126: [4, (b, o) => b.readFloatLE(o)],
};
function accessor(index) {
  const a = json.accessors[index];
  const view = json.bufferViews[a.bufferView];
  const n = components[a.type];
  const [size, read] = readers[a.componentType];
  const stride = view.byteStride || size * n;
  const start = (view.byteOffset || 0) + (a.byteOffset || 0);
  const out = [];
  for (let i = 0; i < a.count; ++i)
    for (let c = 0; c < n; ++c) out.push(read(bin, start + i * stride + c * size));
  return out;
}

const primitive = json.meshes[0].primitives[0];
const position = accessor(primitive.attributes.POSITION);
const normal = accessor(primitive.attributes.NORMAL);
const uv = accessor(primitive.attributes.TEXCOORD_0);
const indices = accessor(primitive.indices);
const p = new Float32Array(3 * indices.length), n = new Float32Array(3 * indices.length);
const t = new Float32Array(2 * indices.length);
indices.forEach((v, c) => {
  for (let k = 0; k < 3; ++k) p[3 * c + k] = position[3 * v + k], n[3 * c + k] = normal[3 * v + k];
  for (let k = 0; k < 2; ++k) t[2 * c + k] = uv[2 * v + k];
});
const tangents = generateTangents(p, n, t);
for (let k = 3; k < tangents.length; k += 4) tangents[k] = -tangents[k];
fs.writeFileSync(output, Buffer.from(tangents.buffer, tangents.byteOffset, tangents.byteLength));
