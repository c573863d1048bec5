// Posed positions and `blended` normals of the morphing test files (tests/data/morph/), as
// three.js computes them, for tests/scenes/threejs_morph_test.cpp. Regenerate with
//
//   bash tests/data/morph/regenerate.sh BUILD_DIR
//
// which installs the pinned three (0.188.0) into BUILD_DIR/npmtools and runs
//
//   node tests/reference/threejs_morph_reference.mjs BUILD_DIR/npmtools
//
// Each file is parsed by three.js's GLTFLoader and its first clip played by three.js's own
// AnimationMixer (or not at all: the rest pose with the file's default weights). Per vertex, by
// three.js's CPU counterparts of its shaders (Mesh/SkinnedMesh.getVertexAttribute):
//   position  morph (relative targets), then skin, then the mesh's matrixWorld: world space, as
//             skinray's PosedCharacter::world_positions
//   normal    as morphnormal_vertex (n + sum influence * dn) and skinnormal_vertex (the blended
//             skin matrix on the direction) do, then the world normal matrix, then normalized
// Output: threejs_morph.json (the cases: file, time, weights, vertex count, offset) and
// threejs_morph.f32 (little-endian float32: per case its positions xyz, then its normals xyz).
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

// FileLoader reports progress with the browser's ProgressEvent, which Node lacks.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) { super(type); Object.assign(this, init); }
};

const tools = path.resolve(process.argv[2] ?? 'usage: threejs_morph_reference.mjs NPMTOOLS');
const three = path.join(tools, 'node_modules/three');
const THREE = await import(pathToFileURL(path.join(three, 'build/three.module.js')));
const { GLTFLoader } = await import(
  pathToFileURL(path.join(three, 'examples/jsm/loaders/GLTFLoader.js')));

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
// Times in seconds of the first clip, null for the rest pose. bulge: the weight between keys, at
// its key of 1 (the full bend) and on the way back; bulge_unskinned (two targets, "bulge" and
// "lean"): the default weights 0 and 0.5, then both targets between keys.
const cases = [
  { file: 'tests/data/morph/bulge.gltf', times: [0.25, 1.0, 1.5] },
  { file: 'tests/data/morph/bulge_unskinned.gltf', times: [null, 0.6, 1.5] },
];

function parse(file) {
  const bytes = fs.readFileSync(file);
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  // Data-URI buffers only: Node's fetch reads them, so no file loading needs shimming.
  return new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
}

const header = { three: THREE.REVISION, cases: [] };
const floats = [];
for (const { file, times } of cases) {
  for (const time of times) {
    // Parsed again per time, so that the rest pose is the file's and not the last time's.
    const gltf = await parse(path.join(repo, file));
    const meshes = [];
    gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
    if (meshes.length !== 1) throw new Error(`${file}: ${meshes.length} meshes, expected 1`);
    const mesh = meshes[0];
    const mixer = new THREE.AnimationMixer(gltf.scene);
    if (time !== null) {
      mixer.clipAction(gltf.animations[0]).play();
      mixer.setTime(time);
    }
    gltf.scene.updateMatrixWorld(true);
    const normalMatrix = new THREE.Matrix3().getNormalMatrix(mesh.matrixWorld);
    const count = mesh.geometry.attributes.position.count;
    const positions = [], normals = [];
    const p = new THREE.Vector3(), n = new THREE.Vector3();
    for (let v = 0; v < count; ++v) {
      mesh.getVertexPosition(v, p).applyMatrix4(mesh.matrixWorld);
      positions.push(p.x, p.y, p.z);
      mesh.getVertexAttribute('normal', v, n).applyMatrix3(normalMatrix).normalize();
      normals.push(n.x, n.y, n.z);
    }
    header.cases.push({
      file, animation: time === null ? -1 : 0, time: time ?? 0,
      weights: Array.from(mesh.morphTargetInfluences), vertices: count, offset: floats.length,
    });
    floats.push(...positions, ...normals);
  }
}

const out = path.join(repo, 'tests/reference/threejs_morph');
const data = Buffer.alloc(floats.length * 4);
floats.forEach((f, i) => data.writeFloatLE(f, i * 4));
fs.writeFileSync(out + '.f32', data);
fs.writeFileSync(out + '.json', JSON.stringify(header, null, 1) + '\n');
console.log(`${out}.json, .f32: ${header.cases.length} cases, ${floats.length * 4} bytes`);
