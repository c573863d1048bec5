// The page of the browser harness (tests/browser/README.md). URL parameters:
//   model=URL      the glTF to load (GLTFLoader)
//   time=S         seconds into clip `clip` (default 0), set with three.js's AnimationMixer
//   material=NAME  materials/NAME.js: the material under test (default stock)
//   readback=1     read back every vertex's world-space normal and position as the GPU computed
//                  them with that material's vertex shader
//   fps=N          then draw N clones of the model with that material and time frames
// The page POSTs one JSON object to /result: {ok: true, ...} or {ok: false, error}.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import * as SkeletonUtils from 'three/addons/utils/SkeletonUtils.js';

const parameters = new URLSearchParams(location.search);

function post(result) {
  return fetch('/result', { method: 'POST', body: JSON.stringify(result) });
}

let reported = false;
function fail(error) {
  if (reported) return;
  reported = true;
  post({ ok: false, error: String(error && error.stack ? error.stack : error) });
}
addEventListener('error', (event) => fail(event.error || event.message));
addEventListener('unhandledrejection', (event) => fail(event.reason));

// WebGL2 with float colour attachments, or a failure that says which is missing.
function checkWebGL(canvas) {
  const gl = canvas.getContext('webgl2');
  if (!gl) throw new Error('WebGL2 is unavailable (canvas.getContext("webgl2") returned null)');
  if (!gl.getExtension('EXT_color_buffer_float'))
    throw new Error('WebGL2 has no EXT_color_buffer_float: a float render target cannot be read');
  const debug = gl.getExtension('WEBGL_debug_renderer_info');
  return {
    gl,
    renderer: debug ? gl.getParameter(debug.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
    version: gl.getParameter(gl.VERSION),
  };
}

// The meshes (skinned or not) in scene traversal order: skinray pose's order of primitives.
function meshesOf(root) {
  const meshes = [];
  root.traverse((object) => { if (object.isMesh) meshes.push(object); });
  return meshes;
}

function poseAt(root, clip, time) {
  const mixer = new THREE.AnimationMixer(root);
  if (clip) mixer.clipAction(clip).play();
  mixer.setTime(time);
  root.updateMatrixWorld(true);
  return mixer;
}

// --- The readback ---------------------------------------------------------------------------
// Each vertex is drawn as one point at the pixel of its index (base + gl_VertexID, row by row)
// of an RGBA32F target: pass 0 writes the world-space normal, pass 1 the world position, alpha 1
// marks a written pixel. The vertex shader is the material's own, with gl_Position replaced at
// its end; the fragment shader only writes the value.
const kReadbackWidth = 1024;

function readbackMaterial(material, state) {
  const readback = material.clone();
  const inner = material.onBeforeCompile;
  const innerKey = material.customProgramCacheKey();
  readback.depthTest = false;
  readback.depthWrite = false;
  readback.transparent = false;
  readback.blending = THREE.NoBlending;
  readback.alphaTest = 0;
  readback.onBeforeCompile = (shader, renderer) => {
    inner.call(readback, shader, renderer);
    if (!shader.vertexShader.includes('#include <defaultnormal_vertex>'))
      throw new Error(`material ${material.type} computes no transformedNormal: cannot read back`);
    Object.assign(shader.uniforms, state.uniforms);
    shader.vertexShader =
      'uniform int readbackPass;\nuniform int readbackBase;\nuniform ivec2 readbackSize;\n' +
      'varying vec4 vReadback;\n' +
      shader.vertexShader.replace(/\}\s*$/, `
  // The readback (tests/browser/page/harness.js): world space as the stock chunks computed it.
  vec3 readbackNormal = inverseTransformDirection( transformedNormal, viewMatrix );
  vec3 readbackPosition = ( modelMatrix * vec4( transformed, 1.0 ) ).xyz;
  vReadback = vec4( readbackPass == 0 ? readbackNormal : readbackPosition, 1.0 );
  int readbackIndex = readbackBase + gl_VertexID;
  vec2 readbackPixel = vec2( readbackIndex % readbackSize.x, readbackIndex / readbackSize.x ) + 0.5;
  gl_Position = vec4( readbackPixel / vec2( readbackSize ) * 2.0 - 1.0, 0.0, 1.0 );
  gl_PointSize = 1.0;
}
`);
    shader.fragmentShader = 'varying vec4 vReadback;\nvoid main() {\n  gl_FragColor = vReadback;\n}\n';
  };
  readback.customProgramCacheKey = () => innerKey + '|skinray-readback';
  return readback;
}

function readBack(renderer, root, meshes, hook) {
  const total = meshes.reduce((n, mesh) => n + mesh.geometry.attributes.position.count, 0);
  const size = new THREE.Vector2(kReadbackWidth, Math.max(1, Math.ceil(total / kReadbackWidth)));
  const target = new THREE.WebGLRenderTarget(size.x, size.y, {
    type: THREE.FloatType, format: THREE.RGBAFormat, depthBuffer: false,
    minFilter: THREE.NearestFilter, magFilter: THREE.NearestFilter,
  });
  const pass = { value: 0 };
  // Swap each mesh, in place (its own node, skeleton and bind matrices), to a readback draw: the
  // readback material and its geometry's attributes without the index, drawn as points.
  const restore = [];
  let base = 0;
  for (const mesh of meshes) {
    const state = { uniforms: { readbackPass: pass, readbackBase: { value: base },
                                readbackSize: { value: size } } };
    const geometry = new THREE.BufferGeometry();
    for (const [name, attribute] of Object.entries(mesh.geometry.attributes))
      geometry.setAttribute(name, attribute);
    geometry.morphAttributes = mesh.geometry.morphAttributes;
    geometry.morphTargetsRelative = mesh.geometry.morphTargetsRelative;
    restore.push([mesh, mesh.material, mesh.geometry, mesh.frustumCulled]);
    mesh.material = readbackMaterial(hook.material(mesh), state);
    mesh.geometry = geometry;
    mesh.frustumCulled = false;
    mesh.isMesh = false;  // WebGLRenderer then draws gl.POINTS; isSkinnedMesh keeps the skinning
    mesh.isPoints = true;
    base += geometry.attributes.position.count;
  }
  const camera = new THREE.Camera();  // identity view: world space is view space
  const visible = [];
  root.traverse((object) => {
    if ((object.isLine || object.isSprite || (object.isPoints && !meshes.includes(object))) &&
        object.visible) {
      visible.push(object);
      object.visible = false;
    }
  });
  const values = [];
  renderer.setRenderTarget(target);
  renderer.setClearColor(0x000000, 0);
  for (const p of [0, 1]) {
    pass.value = p;
    renderer.clear();
    renderer.render(root, camera);
    const pixels = new Float32Array(size.x * size.y * 4);
    renderer.readRenderTargetPixels(target, 0, 0, size.x, size.y, pixels);
    values.push(pixels);
  }
  renderer.setRenderTarget(null);
  for (const object of visible) object.visible = true;
  for (const [mesh, material, geometry, frustumCulled] of restore) {
    mesh.material.dispose();
    mesh.geometry.dispose();
    Object.assign(mesh, { material, geometry, frustumCulled, isMesh: true, isPoints: false });
  }
  target.dispose();
  const normals = [], positions = [];
  let unwritten = 0;
  for (let i = 0; i < total; ++i) {
    if (values[0][4 * i + 3] !== 1 || values[1][4 * i + 3] !== 1) ++unwritten;
    for (let c = 0; c < 3; ++c) {
      normals.push(values[0][4 * i + c]);
      positions.push(values[1][4 * i + c]);
    }
  }
  return {
    vertices: total, unwritten, normals, positions,
    meshes: restore.map(([mesh, , geometry]) => ({
      name: mesh.name, skinned: mesh.isSkinnedMesh === true,
      vertices: geometry.attributes.position.count,
    })),
  };
}

// --- Frames per second ----------------------------------------------------------------------
// `count` clones of the model (SkeletonUtils.clone: their own skeletons), each with its own
// mixer playing the clip, drawn with the hook's material into the 640x480 canvas; each frame
// advances every mixer by 1/60 s and ends with a 1-pixel readPixels so that the frame is done.
function measureFps(renderer, gltf, clip, hook, count, gl) {
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const extent = box.getSize(new THREE.Vector3()).length();
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.5));
  const light = new THREE.DirectionalLight(0xffffff, 2.0);
  light.position.set(1, 2, 3);
  scene.add(light);
  const columns = Math.ceil(Math.sqrt(count));
  const mixers = [];
  for (let k = 0; k < count; ++k) {
    const clone = SkeletonUtils.clone(gltf.scene);
    clone.position.set((k % columns - columns / 2) * extent, (Math.floor(k / columns) - columns / 2) * extent, 0);
    clone.traverse((object) => { if (object.isMesh) object.material = hook.material(object); });
    scene.add(clone);
    const mixer = new THREE.AnimationMixer(clone);
    if (clip) mixer.clipAction(clip).play();
    mixer.setTime((k * 0.37) % Math.max(clip ? clip.duration : 1, 1e-3));
    mixers.push(mixer);
  }
  const camera = new THREE.PerspectiveCamera(45, 640 / 480, extent * 0.1, extent * 10 * columns);
  camera.position.set(0, 0, extent * columns * 1.3);
  camera.lookAt(0, 0, 0);
  renderer.setRenderTarget(null);
  renderer.setSize(640, 480, false);
  const pixel = new Uint8Array(4);
  const frame = () => {
    for (const mixer of mixers) mixer.update(1 / 60);
    renderer.render(scene, camera);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
  };
  for (let k = 0; k < 5; ++k) frame();  // shaders compiled, textures uploaded
  let frames = 0;
  const start = performance.now();
  let elapsed = 0;
  while (frames < 10 || (elapsed < 3000 && frames < 300)) {
    frame();
    ++frames;
    elapsed = performance.now() - start;
  }
  const triangles = renderer.info.render.triangles;
  // The share of the canvas the clones cover: the frames drew them, not an empty view.
  const image = new Uint8Array(640 * 480 * 4);
  renderer.setClearColor(0x000000, 0);
  renderer.render(scene, camera);
  gl.readPixels(0, 0, 640, 480, gl.RGBA, gl.UNSIGNED_BYTE, image);
  let covered = 0;
  for (let i = 3; i < image.length; i += 4) covered += image[i] > 0;
  return { instances: count, frames, seconds: elapsed / 1000, fps: frames / (elapsed / 1000),
           triangles_per_frame: triangles, canvas: '640x480', covered: covered / (640 * 480) };
}

async function main() {
  const canvas = document.getElementById('canvas');
  const webgl = checkWebGL(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, context: webgl.gl, antialias: false });
  const materialName = parameters.get('material') || 'stock';
  if (!/^[a-z0-9_-]+$/.test(materialName)) throw new Error(`bad material name ${materialName}`);
  const hook = await import(`./materials/${materialName}.js`);
  const gltf = await new GLTFLoader().loadAsync(parameters.get('model'));
  const clipIndex = Number(parameters.get('clip') || 0);
  const clip = gltf.animations[clipIndex];
  if (gltf.animations.length && !clip) throw new Error(`no clip ${clipIndex}`);
  const time = Number(parameters.get('time') || 0);
  const meshes = meshesOf(gltf.scene);
  if (!meshes.length) throw new Error('the model has no mesh');
  const result = {
    ok: true, webgl: { renderer: webgl.renderer, version: webgl.version },
    three: THREE.REVISION, material: materialName, description: hook.description,
    clip: clip ? { index: clipIndex, name: clip.name, duration: clip.duration } : null, time,
  };
  poseAt(gltf.scene, clip, time);
  if (parameters.get('readback') === '1') result.readback = readBack(renderer, gltf.scene, meshes, hook);
  const fps = Number(parameters.get('fps') || 0);
  if (fps > 0) result.fps = measureFps(renderer, gltf, clip, hook, fps, webgl.gl);
  reported = true;
  await post(result);
}

main().catch(fail);
