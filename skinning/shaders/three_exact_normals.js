// skinray's exact normals in three.js: patches a standard material's skinning normal chunk so
// that a mesh baked by `skinray bake` is shaded with the exact normal (and, under USE_TANGENT,
// the exact tangent) instead of the blended matrix's. Positions stay three.js's own.
//
//   import { useExactNormals } from './three_exact_normals.js';
//   gltf.scene.traverse((o) => { if (o.isSkinnedMesh) useExactNormals(o); });
//
// three.js's GLTFLoader gives the baked attributes as `_exact_joints_0`, `_exact_weights_0`,
// `_exact_a_0`, `_exact_b_0` (one set per 4 influences) and the primitive's extras as
// geometry.userData.skinray_exact. EXACT_NORMAL_GLSL is the text of exact_normal.glsl beside
// this file (a test keeps the two equal).

export const EXACT_NORMAL_GLSL = `// skinray's exact normal in a vertex shader (GLSL ES 3.0), from the data that skinray bake writes
// (skinning/README.md, "The exact normal (eq. 1)" and "Exact normals in an engine").
//
// Per influence i of the exact list (the zero-weight bones of the one-ring included): the bone
// matrix M_i (object space), the weight w_i, and a_i = g_i . t1, b_i = g_i . t2, the weight
// gradient in the rest frame (t1, t2) that exact_rest_frame() rebuilds from the rest normal. With
// p_i = M_i v', v = sum w_i p_i and A = sum w_i Mbar_i:
//   J t = A t + sum_i (g_i . t) (p_i - v),   n = normalize(J t1 x J t2).
// sum_i a_i (p_i - v) = sum_i a_i p_i - (sum_i a_i) v: one pass over the influences.

// The right-handed orthonormal frame (t1, t2, n) of a unit normal (Duff et al. 2017), with the
// sign taken as n.z >= 0 ? 1 : -1 (GLSL's sign(0.0) is 0): the frame the baked a_i, b_i are in.
void exact_rest_frame(vec3 n, out vec3 t1, out vec3 t2) {
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float b = n.x * n.y * a;
  t1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
  t2 = vec3(b, s + n.y * n.y * a, -n.y);
}

// The sums of the influences seen so far.
struct ExactSkin {
  vec3 position;  // sum w_i p_i
  mat3 blend;     // A = sum w_i Mbar_i
  vec3 moment_a;  // sum a_i p_i
  vec3 moment_b;  // sum b_i p_i
  float sum_a;    // sum a_i
  float sum_b;    // sum b_i
};

ExactSkin exact_skin_begin() {
  return ExactSkin(vec3(0.0), mat3(0.0), vec3(0.0), vec3(0.0), 0.0, 0.0);
}

// Adds influence (M, w, a, b) at rest position "rest".
void exact_skin_add(inout ExactSkin skin, mat4 bone, float w, float a, float b, vec3 rest) {
  vec3 p = (bone * vec4(rest, 1.0)).xyz;
  skin.position += w * p;
  skin.blend += w * mat3(bone);
  skin.moment_a += a * p;
  skin.moment_b += b * p;
  skin.sum_a += a;
  skin.sum_b += b;
}

// J t1 and J t2 once every influence is added.
void exact_skin_frame(ExactSkin skin, vec3 t1, vec3 t2, out vec3 j1, out vec3 j2) {
  j1 = skin.blend * t1 + skin.moment_a - skin.sum_a * skin.position;
  j2 = skin.blend * t2 + skin.moment_b - skin.sum_b * skin.position;
}

// The exact normal (unit; the rest normal's image where J t1 x J t2 is zero).
vec3 exact_skin_normal(ExactSkin skin, vec3 rest_normal) {
  vec3 t1, t2, j1, j2;
  exact_rest_frame(rest_normal, t1, t2);
  exact_skin_frame(skin, t1, t2, j1, j2);
  vec3 n = cross(j1, j2);
  float len2 = dot(n, n);
  return len2 > 0.0 ? n * inversesqrt(len2) : normalize(skin.blend * rest_normal);
}

// The exact image of a rest tangent t (not normalized): J t = c J t1 + d J t2 with t's
// coordinates c = t . t1, d = t . t2 in the rest frame (t lies in the rest tangent plane).
vec3 exact_skin_tangent(ExactSkin skin, vec3 rest_normal, vec3 tangent) {
  vec3 t1, t2, j1, j2;
  exact_rest_frame(rest_normal, t1, t2);
  exact_skin_frame(skin, t1, t2, j1, j2);
  return dot(tangent, t1) * j1 + dot(tangent, t2) * j2;
}
`;

// The vertex shader's text for `sets` attribute sets: declarations after three.js's skinning
// declarations, and the exact sums in place of its skinning normal chunk (where only the
// `position` attribute and `objectNormal` exist, not `transformed`).
export function exactNormalShader(vertexShader, sets) {
  let declarations = 'uniform float exactGradientScale;\n';
  let sums = '\tExactSkin exactSkin = exact_skin_begin();\n';
  for (let s = 0; s < sets; ++s) {
    declarations += `attribute vec4 _exact_joints_${s};\nattribute vec4 _exact_weights_${s};\n` +
        `attribute vec4 _exact_a_${s};\nattribute vec4 _exact_b_${s};\n`;
    for (const c of ['x', 'y', 'z', 'w'])
      sums += `\texact_skin_add(exactSkin, bindMatrixInverse * getBoneMatrix(_exact_joints_${s}.${c})` +
          ` * bindMatrix, _exact_weights_${s}.${c}, exactGradientScale * _exact_a_${s}.${c},` +
          ` exactGradientScale * _exact_b_${s}.${c}, position);\n`;
  }
  const chunk = `#ifdef USE_SKINNING
${sums}\tvec3 exactRestNormal = normalize(objectNormal);
\t#ifdef USE_TANGENT
\tobjectTangent = exact_skin_tangent(exactSkin, exactRestNormal, objectTangent);
\t#endif
\tobjectNormal = exact_skin_normal(exactSkin, exactRestNormal);
#endif
`;
  const patched = vertexShader
      .replace('#include <skinning_pars_vertex>',
               `#include <skinning_pars_vertex>\n#ifdef USE_SKINNING\n${declarations}${EXACT_NORMAL_GLSL}\n#endif`)
      .replace('#include <skinnormal_vertex>', chunk);
  if (patched.indexOf('exact_skin_normal(exactSkin') < 0)
    throw new Error('skinray: this material has no skinning normal chunk to patch');
  return patched;
}

// Makes `mesh` (a SkinnedMesh from a baked file) use the exact normals: its material (each of
// them, for an array) is cloned and patched, after any onBeforeCompile it already had. Returns
// the new material (or array). Throws where the geometry carries no baked data.
export function useExactNormals(mesh) {
  const data = mesh.geometry.userData.skinray_exact;
  if (!data || !mesh.geometry.getAttribute('_exact_joints_0'))
    throw new Error('skinray: ' + (mesh.name || 'the mesh') + ' has no baked exact-normal data (skinray bake)');
  const sets = data.sets, scale = data.gradient_scale;
  const patch = (original) => {
    const material = original.clone();
    const before = original.onBeforeCompile;
    const key = original.customProgramCacheKey.bind(original);
    material.onBeforeCompile = (shader, renderer) => {
      before.call(material, shader, renderer);
      shader.uniforms.exactGradientScale = {value: scale};
      shader.vertexShader = exactNormalShader(shader.vertexShader, sets);
    };
    material.customProgramCacheKey = () => `${key()}|skinray-exact-${sets}`;
    return material;
  };
  mesh.material = Array.isArray(mesh.material) ? mesh.material.map(patch) : patch(mesh.material);
  return mesh.material;
}
