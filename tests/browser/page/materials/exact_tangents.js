// The exact material with a flat normal map, so that three.js compiles its tangent path
// (USE_TANGENT: objectTangent = J t, three_exact_normals.js) on a baked file with TANGENT; the
// flat map leaves the shading normal as it is, and the readback checks the normals still are
// skinray's exact ones.
import * as THREE from 'three';
import { useExactNormals } from '/skinray/three_exact_normals.js';

export const description = "skinray's exact normals and tangents (USE_TANGENT, a flat normal map)";

export function material(mesh) {
  if (!mesh.geometry.getAttribute('tangent'))
    throw new Error(`${mesh.name || 'the mesh'} has no TANGENT: three.js would not define USE_TANGENT`);
  const exact = useExactNormals(mesh);
  const flat = new THREE.DataTexture(new Uint8Array([128, 128, 255, 255]), 1, 1);
  flat.needsUpdate = true;
  exact.normalMap = flat;
  exact.needsUpdate = true;
  // three.js passes its program parameters to onBeforeCompile: fail unless the tangent path is on.
  const patch = exact.onBeforeCompile;
  exact.onBeforeCompile = (parameters, renderer) => {
    if (!parameters.vertexTangents)
      throw new Error('three.js compiled the exact material without USE_TANGENT');
    patch(parameters, renderer);
  };
  return exact;
}
