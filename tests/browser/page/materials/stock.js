// The stock material: three.js's own skinning chunks, as GLTFLoader made the material.
//
// A material module (index.html?material=NAME loads materials/NAME.js) exports
//   material(mesh): the three.js material to draw `mesh` with, after GLTFLoader loaded it. It
//     may patch the shader with onBeforeCompile (then also set customProgramCacheKey); the
//     readback pass chains its own patch after it, and the frame-rate pass draws it as it is.
// The readback reads `objectNormal` after the skinning chunks (as `transformedNormal`, in view
// space, turned to world space) and `transformed` (the skinned position): a module patches
// those, at `#include <skinnormal_vertex>` for example, not gl_Position.
export const description = "three.js's stock material (its skinning chunks: the blended matrix)";

export function material(mesh) {
  return mesh.material;
}
