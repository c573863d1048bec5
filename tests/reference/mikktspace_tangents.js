// Expected MikkTSpace tangents for the tangent generator's tests, from the reference code: the
// npm package `mikktspace` (Mikkelsen's algorithm compiled to WebAssembly). Regenerate with
//
//   d=$(mktemp -d) && npm install --prefix "$d" mikktspace@1.1.1 &&
//     NODE_PATH="$d/node_modules" node tests/reference/mikktspace_tangents.js \
//     > tests/reference/mikktspace_tangents.json
//
// The package takes unindexed triangles (9 position, 9 normal, 6 UV floats each) and returns 4
// floats per corner. Its sign is negated here for glTF's UV convention (as three.js's
// computeMikkTSpaceTangents does), so that `w` is glTF's TANGENT.w: bitangent = w (n x t).
// Every input is rounded to float32 before it is printed, so that the C++ test reads the very
// floats the reference saw.
'use strict';
const { generateTangents } = require('mikktspace');

// A deterministic generator, so that the meshes are the same on every run.
function lcg(seed) {
  let state = seed >>> 0;
  return () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return state / 4294967296;
  };
}

function normalize([x, y, z]) {
  const l = Math.hypot(x, y, z);
  return [x / l, y / l, z / l];
}

// A grid of (nu+1) x (nv+1) vertices from `vertex(i, j)` -> {p, n, uv}, two triangles per cell,
// as an unindexed triangle soup. `flip` reverses the diagonal of every other cell.
function grid(nu, nv, vertex) {
  const tris = [];
  for (let j = 0; j < nv; ++j)
    for (let i = 0; i < nu; ++i) {
      const a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
      if ((i + j) % 2 === 0) tris.push([a, b, c], [a, c, d]);
      else tris.push([a, b, d], [b, c, d]);
    }
  return tris;
}

const meshes = {};

// A UV sphere: a seam at u = 0/1 (the same positions and normals, different UVs) and poles where
// one corner of each triangle has many UVs.
meshes.uv_sphere = grid(12, 8, (i, j) => {
  const phi = (2 * Math.PI * i) / 12, theta = (Math.PI * j) / 8;
  const p = [Math.sin(theta) * Math.cos(phi), Math.cos(theta), Math.sin(theta) * Math.sin(phi)];
  return { p, n: p, uv: [i / 12, j / 8] };
});

// A bent sheet whose UVs are mirrored at x = 0 (u = |x|): the corners on the mirror line are
// shared by triangles of both orientations, so MikkTSpace splits their tangents by handedness.
meshes.mirrored_sheet = grid(8, 4, (i, j) => {
  const x = i / 4 - 1, y = j / 4;
  const p = [x, y, 0.2 * Math.sin(2 * x) + 0.1 * y * y];
  const n = normalize([-0.4 * Math.cos(2 * x), -0.2 * y, 1]);
  return { p, n, uv: [Math.abs(x), 1 - y] };
});

// A cube with hard edges: 6 faces, 4 corners each, flat normals, one UV square per face.
meshes.hard_cube = (() => {
  const tris = [];
  const axes = [[0, 1, 2], [1, 2, 0], [2, 0, 1]];
  for (const [a, b, c] of axes)
    for (const s of [1, -1]) {
      const corner = (u, v) => {
        const p = [0, 0, 0];
        p[a] = s; p[b] = s * (2 * u - 1); p[c] = 2 * v - 1;
        const n = [0, 0, 0];
        n[a] = s;
        return { p, n, uv: [u, v] };
      };
      const q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
      tris.push([q[0], q[1], q[2]], [q[0], q[2], q[3]]);
    }
  return tris;
})();

// A jittered, curved patch with distorted UVs and normals that are not the face normals: the
// angle weights, the projection onto each corner's normal and the averaging all show.
meshes.jittered_patch = (() => {
  const random = lcg(7);
  const jitter = [];
  for (let k = 0; k < 7 * 7; ++k) jitter.push([random() - 0.5, random() - 0.5, random() - 0.5]);
  return grid(6, 6, (i, j) => {
    const [jx, jy, jz] = jitter[j * 7 + i];
    const x = i / 6 + 0.05 * jx, y = j / 6 + 0.05 * jy;
    const p = [x, y, 0.3 * x * y + 0.02 * jz];
    const n = normalize([-0.3 * y + 0.2 * jz, -0.3 * x + 0.2 * jx, 1]);
    return { p, n, uv: [x * x + 0.3 * y, y + 0.1 * Math.sin(3 * x)] };
  });
})();

// Degenerate input: a triangle with two equal corners, one with collinear UVs (zero UV area)
// beside a good one, one with no UV area at all, and an isolated good triangle.
meshes.degenerate = (() => {
  const v = (p, n, uv) => ({ p, n: normalize(n), uv });
  const z = [0, 0, 1];
  return [
    [v([0, 0, 0], z, [0, 0]), v([1, 0, 0], z, [1, 0]), v([0, 1, 0], z, [0, 1])],
    [v([1, 0, 0], z, [1, 0]), v([1, 1, 0], z, [1, 1]), v([0, 1, 0], z, [0, 1])],
    [v([1, 0, 0], z, [1, 0]), v([1, 0, 0], z, [1, 0]), v([1, 1, 0], z, [1, 1])],
    [v([1, 0, 0], z, [1, 0]), v([2, 0, 0], z, [2, 0]), v([1, 1, 0], z, [3, 0])],
    [v([5, 0, 0], z, [0.5, 0.5]), v([6, 0, 0], z, [0.5, 0.5]), v([5, 1, 0], z, [0.5, 0.5])],
    [v([8, 0, 0], [0.1, 0, 1], [0, 0]), v([9, 0, 0], z, [0, 1]), v([8, 1, 0], z, [-1, 0])],
  ];
})();

const f32 = (x) => Math.fround(x);
const out = { source: 'npm mikktspace@1.1.1, sign negated for glTF', meshes: [] };
for (const [name, tris] of Object.entries(meshes)) {
  const positions = [], normals = [], uvs = [];
  for (const tri of tris)
    for (const corner of tri) {
      positions.push(...corner.p.map(f32));
      normals.push(...corner.n.map(f32));
      uvs.push(...corner.uv.map(f32));
    }
  const tangents = Array.from(
      generateTangents(new Float32Array(positions), new Float32Array(normals),
                       new Float32Array(uvs)));
  if (tangents.length !== 4 * tris.length * 3) throw new Error(name + ': no tangents');
  for (let k = 3; k < tangents.length; k += 4) tangents[k] = -tangents[k];
  out.meshes.push({ name, positions, normals, uvs, tangents });
}
// Shortest round-trip text of each float32, one mesh array per line.
const text = JSON.stringify(out)
    .replace(/,"(meshes|positions|normals|uvs|tangents|name)"/g, ',\n"$1"');
process.stdout.write(text + '\n');
