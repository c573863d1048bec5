// skinray's exact normals: skinning/shaders/three_exact_normals.js (served at /skinray/) on a
// file baked by `skinray bake`, as a user's page would use it.
import { useExactNormals } from '/skinray/three_exact_normals.js';

export const description = "skinray's exact normals (three_exact_normals.js on the baked data)";

export function material(mesh) {
  return useExactNormals(mesh);
}
