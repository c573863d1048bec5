// The browser harness (tests/browser/README.md): a glTF posed by three.js in headless Chromium
// (its GLTFLoader, its AnimationMixer, a material's vertex shader on WebGL2 through SwiftShader),
// every vertex's world-space normal and position read back from the GPU and compared with
// `skinray pose --method M` at the same time; and, with --fps, frames per second of the material
// on many clones of the model (reported, not asserted).
//
//   node normals_test.mjs --skinray BIN --model FILE --time S [--clip N] [--material stock]
//     [--method blended] [--fps N] [--bake float|snorm16|snorm8] [--modules DIR ...]
//     [--work DIR] [--timeout S] [--chromium-flag F ...]
//   node normals_test.mjs --skinray BIN --scene NAME [--bumps 1] --time S ...: a built-in baked
//     by `skinray bake --scene NAME --resolution 16` (with --bumps: its UVs and tangents).
//
// --bake P: the model is first baked by `skinray bake --precision P` (the exact method's data
// for the shader) and the baked file is what both the browser and skinray pose see.
//
// Exit 0: passed; 1: failed (also when WebGL2 or its float render targets are unavailable);
// 77: skipped, saying why (no chromium on PATH, three.js not installed, the model absent).
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const kSkip = 77;
const here = path.dirname(fileURLToPath(import.meta.url));

function parseArguments(argv) {
  const options = { material: 'stock', clip: 0, modules: [], chromiumFlags: [], fps: 0, timeout: 180 };
  for (let k = 0; k < argv.length; k += 2) {
    const name = argv[k].replace(/^--/, ''), value = argv[k + 1];
    if (value === undefined) throw new Error(`${argv[k]} needs a value`);
    if (name === 'modules') options.modules.push(value);
    else if (name === 'chromium-flag') options.chromiumFlags.push(value);
    else options[name] = value;
  }
  if (options.scene) {  // a built-in, written and baked by skinray itself
    options.model = `(built-in ${options.scene})`;
    options.bake = options.bake || 'float';
  }
  for (const required of ['model', 'time']) {
    if (options[required] === undefined) throw new Error(`--${required} is required`);
  }
  if (options.method && !options.skinray) throw new Error('--method needs --skinray');
  options.fps = Number(options.fps);
  options.timeout = Number(options.timeout);
  return options;
}

function skip(message) {
  console.log(`skipped: ${message}`);
  process.exit(kSkip);
}

function onPath(name) {
  for (const folder of (process.env.PATH || '').split(':')) {
    const candidate = path.join(folder || '.', name);
    try {
      fs.accessSync(candidate, fs.constants.X_OK);
      return candidate;
    } catch {}
  }
  return null;
}

// --- skinray pose's PLY --------------------------------------------------------------------
// Binary little endian, `element vertex N` of float x y z nx ny nz (then any more properties:
// tangents, colours), then faces: only the vertices are read.
const kPlySizes = { char: 1, uchar: 1, int8: 1, uint8: 1, short: 2, ushort: 2, int16: 2,
                    uint16: 2, int: 4, uint: 4, int32: 4, uint32: 4, float: 4, float32: 4,
                    double: 8, float64: 8 };

export function readPly(file) {
  const bytes = fs.readFileSync(file);
  const end = bytes.indexOf('end_header\n');
  if (end < 0) throw new Error(`${file}: no PLY header`);
  const header = bytes.subarray(0, end).toString('latin1').split('\n');
  if (!header.includes('format binary_little_endian 1.0'))
    throw new Error(`${file}: not binary little endian PLY`);
  let count = -1;
  const properties = [];
  let inVertex = false;
  for (const line of header) {
    const words = line.trim().split(/\s+/);
    if (words[0] === 'element') {
      inVertex = words[1] === 'vertex';
      if (inVertex) count = Number(words[2]);
    } else if (words[0] === 'property' && inVertex) {
      if (words[1] === 'list') throw new Error(`${file}: a list property in vertex`);
      properties.push({ name: words[2], type: words[1] });
    }
  }
  let offset = 0, stride = 0;
  const at = {};
  for (const p of properties) {
    at[p.name] = { offset: stride, type: p.type };
    stride += kPlySizes[p.type];
  }
  for (const name of ['x', 'y', 'z', 'nx', 'ny', 'nz'])
    if (!at[name] || at[name].type !== 'float') throw new Error(`${file}: no float ${name}`);
  const view = new DataView(bytes.buffer, bytes.byteOffset + end + 'end_header\n'.length);
  const positions = new Float64Array(3 * count), normals = new Float64Array(3 * count);
  for (let i = 0; i < count; ++i, offset += stride) {
    ['x', 'y', 'z'].forEach((n, c) => { positions[3 * i + c] = view.getFloat32(offset + at[n].offset, true); });
    ['nx', 'ny', 'nz'].forEach((n, c) => { normals[3 * i + c] = view.getFloat32(offset + at[n].offset, true); });
  }
  return { count, positions, normals };
}

// --- The comparison -------------------------------------------------------------------------
function percentile(sorted, p) {
  // Nearest rank: the smallest value with at least p of the values at or below it.
  return sorted[Math.max(0, Math.ceil(p * sorted.length) - 1)];
}

// Angles (degrees, atan2 of |a x b| and a . b: exact near 0) and position errors per vertex.
export function compare(browser, reference) {
  const angles = [];
  let positionError = 0, worstVertex = -1, worstAngle = -1;
  const low = [Infinity, Infinity, Infinity], high = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < reference.count; ++i) {
    const a = browser.normals.slice(3 * i, 3 * i + 3);
    const b = reference.normals.slice(3 * i, 3 * i + 3);
    const cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const angle = Math.atan2(Math.hypot(...cross), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * 180 / Math.PI;
    angles.push(Number.isFinite(angle) ? angle : 180);
    if (!(angle <= worstAngle)) worstAngle = angle, worstVertex = i;
    let d = 0;
    for (let c = 0; c < 3; ++c) {
      const r = reference.positions[3 * i + c];
      low[c] = Math.min(low[c], r), high[c] = Math.max(high[c], r);
      d += (browser.positions[3 * i + c] - r) ** 2;
    }
    positionError = Math.max(positionError, Number.isFinite(d) ? Math.sqrt(d) : Infinity);
  }
  const diagonal = Math.hypot(high[0] - low[0], high[1] - low[1], high[2] - low[2]);
  const sorted = Float64Array.from(angles).sort();
  return {
    vertices: reference.count, p99: percentile(sorted, 0.99), max: sorted[sorted.length - 1],
    worstVertex, positionError, diagonal, relativePosition: positionError / diagonal,
  };
}

// --- The loopback server --------------------------------------------------------------------
const kTypes = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript',
                 '.json': 'application/json', '.gltf': 'model/gltf+json', '.glb': 'model/gltf-binary',
                 '.bin': 'application/octet-stream', '.png': 'image/png', '.jpg': 'image/jpeg',
                 '.jpeg': 'image/jpeg', '.ktx2': 'image/ktx2', '.webp': 'image/webp' };

// Serves `mounts` ({'/prefix/': folder}) on 127.0.0.1, a free port, GET only, nothing outside
// each folder; a POST to /result resolves `result` with its body.
function startServer(mounts) {
  let resolveResult;
  const result = new Promise((resolve) => { resolveResult = resolve; });
  const server = http.createServer((request, response) => {
    const url = new URL(request.url, 'http://127.0.0.1');
    if (request.method === 'POST' && url.pathname === '/result') {
      const chunks = [];
      request.on('data', (chunk) => chunks.push(chunk));
      request.on('end', () => {
        response.end('ok');
        resolveResult(Buffer.concat(chunks).toString('utf8'));
      });
      return;
    }
    const prefix = Object.keys(mounts).find((p) => url.pathname.startsWith(p));
    let file = null;
    if (request.method === 'GET' && prefix) {
      const root = path.resolve(mounts[prefix]);
      const candidate = path.resolve(root, '.' + path.sep + decodeURIComponent(url.pathname.slice(prefix.length)));
      if (candidate.startsWith(root + path.sep) && fs.existsSync(candidate) && fs.statSync(candidate).isFile())
        file = candidate;
    }
    if (!file) {
      response.writeHead(404).end(`not found: ${url.pathname}`);
      return;
    }
    response.writeHead(200, { 'Content-Type': kTypes[path.extname(file).toLowerCase()] || 'application/octet-stream',
                              'Cache-Control': 'no-store' });
    fs.createReadStream(file).pipe(response);
  });
  return new Promise((resolve, reject) => {
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => resolve({ server, port: server.address().port, result }));
  });
}

// --- Chromium -------------------------------------------------------------------------------
// Headless, WebGL2 on SwiftShader (the software renderer), a fresh profile, no sandbox (CI runs
// as root). Its own process group, so that the test stops it and its children.
function startChromium(binary, url, work, extraFlags, limit) {
  const flags = ['--headless=new', '--no-sandbox', '--use-angle=swiftshader',
                 '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--disable-dev-shm-usage',
                 '--no-first-run', '--no-default-browser-check', '--disable-extensions',
                 '--disable-background-networking', '--disable-component-update',
                 `--user-data-dir=${path.join(work, 'profile')}`, '--window-size=640,480', ...extraFlags, url];
  const log = fs.openSync(path.join(work, 'chromium.log'), 'w');
  // Under timeout(1) where it exists: the browser ends even if this script is killed.
  const timeout = onPath('timeout');
  const [command, argv] = timeout ? [timeout, ['-s', 'KILL', String(limit + 30), binary, ...flags]]
                                  : [binary, flags];
  const child = spawn(command, argv, { detached: true, stdio: ['ignore', log, log] });
  fs.closeSync(log);
  return child;
}

function stopChromium(child) {
  if (child.exitCode !== null || child.signalCode !== null) return;
  try {
    process.kill(-child.pid, 'SIGKILL');
  } catch {}
}

// three.js's package folder and Chromium's binary; skips (exit 77) when either is missing.
function findTools(options) {
  const three = options.modules.map((m) => path.join(m, 'three')).find((m) =>
    fs.existsSync(path.join(m, 'build/three.module.js')));
  if (!three)
    skip(`three.js is not installed in ${options.modules.join(' or ')} (npm ci in tests/browser; ` +
         '.ci/run installs it into the build folder): nothing is checked in a browser');
  const chromium = ['chromium', 'chromium-browser', 'google-chrome'].map(onPath).find(Boolean);
  if (!chromium)
    skip('Chromium is not installed (Debian package chromium; .ci/run installs it): nothing is checked in a browser');
  return { three, chromium };
}

async function runPage(options, tools, work, query) {
  const { three, chromium } = tools;
  const model = path.resolve(options.model);
  const { server, port, result } = await startServer({
    '/three/': three, '/model/': path.dirname(model),
    '/skinray/': path.join(here, '../../skinning/shaders'), '/': path.join(here, 'page') });
  const url = `http://127.0.0.1:${port}/index.html?model=/model/${encodeURIComponent(path.basename(model))}&${query}`;
  console.log(`page: ${url}`);
  const child = startChromium(chromium, url, work, options.chromiumFlags, options.timeout);
  const stop = () => { stopChromium(child); process.exit(1); };
  process.once('SIGTERM', stop).once('SIGINT', stop);
  let timer;
  try {
    const exited = new Promise((_, reject) => child.on('exit', (code, signal) =>
      reject(new Error(`chromium exited (${signal || code}) before the page reported; ${path.join(work, 'chromium.log')}`))));
    const timeout = new Promise((_, reject) => {
      timer = setTimeout(() => reject(new Error(`the page did not report within ${options.timeout} s; ` +
                                                `${path.join(work, 'chromium.log')}`)), options.timeout * 1000);
    });
    return JSON.parse(await Promise.race([result, exited, timeout]));
  } finally {
    process.off('SIGTERM', stop).off('SIGINT', stop);
    clearTimeout(timer);
    stopChromium(child);
    server.closeAllConnections();
    server.close();
  }
}

function fixed(x, digits) {
  return x < 10 ** -digits && x > 0 ? x.toExponential(1) : x.toFixed(digits);
}

async function main() {
  const options = parseArguments(process.argv.slice(2));
  if (!options.scene && !fs.existsSync(options.model)) skip(`${options.model} is absent`);
  const tools = findTools(options);
  const work = path.resolve(options.work || fs.mkdtempSync('/tmp/skinray-browser-'));
  fs.mkdirSync(work, { recursive: true });
  fs.rmSync(path.join(work, 'profile'), { recursive: true, force: true });  // a fresh profile
  if (options.bake) {
    const stem = options.scene || path.parse(options.model).name;
    const baked = path.join(work, stem + '_baked.glb');
    const input = options.scene
        ? ['--scene', options.scene, '--resolution', '16', ...(options.bumps ? ['--bumps'] : [])]
        : [options.model];
    const bake = spawnSync(options.skinray, ['bake', ...input, '-o', baked, '--precision',
                                             options.bake, '--quiet'], { encoding: 'utf8' });
    if (bake.status !== 0) throw new Error(`skinray bake failed (${bake.status}): ${bake.stdout}${bake.stderr}`);
    console.log(bake.stdout.trim());
    options.model = baked;
  }
  const name = path.basename(options.model);

  // skinray's pose first: a model it refuses fails here, not in the browser.
  let reference = null;
  if (options.method) {
    const ply = path.join(work, 'pose.ply');
    const pose = spawnSync(options.skinray, ['pose', options.model, '--anim', String(options.clip),
                                             '--time', String(options.time), '--method', options.method,
                                             '--quiet', '--out', ply], { encoding: 'utf8' });
    if (pose.status !== 0) throw new Error(`skinray pose failed (${pose.status}): ${pose.stdout}${pose.stderr}`);
    reference = readPly(ply);
  }

  const query = new URLSearchParams({ time: String(options.time), clip: String(options.clip),
                                      material: options.material });
  if (reference) query.set('readback', '1');
  if (options.fps > 0) query.set('fps', String(options.fps));
  const page = await runPage(options, tools, work, query.toString());
  if (!page.ok) throw new Error(`the page failed: ${page.error}`);
  console.log(`three.js r${page.three}, ${page.webgl.version}, ${page.webgl.renderer}`);
  console.log(`${name}: clip ${page.clip ? `${page.clip.index} "${page.clip.name}" (${page.clip.duration} s)` : 'none'} at ${page.time} s`);

  let failures = [];
  if (reference) {
    const readback = page.readback;
    console.log(`meshes: ${readback.meshes.map((m) => `${m.name || '(unnamed)'} ${m.vertices}${m.skinned ? ' skinned' : ''}`).join(', ')}`);
    if (readback.vertices !== reference.count)
      throw new Error(`the browser read back ${readback.vertices} vertices, skinray pose wrote ${reference.count}`);
    if (readback.unwritten) failures.push(`${readback.unwritten} vertices were not drawn by the readback`);
    const c = compare(readback, reference);
    console.log(`${options.material === 'stock' ? 'stock three.js' : `three.js ${options.material}`} vs skinray ${options.method}: ` +
                `p99 ${fixed(c.p99, 4)} deg, max ${fixed(c.max, 4)} deg (vertex ${c.worstVertex}) over ${c.vertices} vertices; ` +
                `positions within ${c.relativePosition.toExponential(2)} of the bounding box's diagonal (${c.diagonal.toPrecision(4)})`);
    if (!(c.p99 < 0.05)) failures.push(`p99 ${c.p99} degrees is not under 0.05`);
    if (!(c.max < 0.5)) failures.push(`max ${c.max} degrees is not under 0.5`);
    if (!(c.relativePosition < 1e-4)) failures.push(`positions differ by ${c.relativePosition} of the diagonal, not under 1e-4`);
  }
  if (page.fps) {
    const f = page.fps;
    console.log(`frames per second, ${options.material} material: ${f.fps.toFixed(1)} fps (${(1000 / f.fps).toFixed(1)} ms a frame) ` +
                `with ${f.instances} skinned clones of ${name}, ${f.triangles_per_frame} triangles a frame, ${f.canvas} ` +
                `(${(100 * f.covered).toFixed(0)}% of it covered), ` +
                `${f.frames} frames in ${f.seconds.toFixed(2)} s (software rendering: CPU cost, not GPU cost)`);
    if (!(f.covered > 0.01)) failures.push(`the clones cover ${f.covered} of the canvas: nothing was drawn`);
  }
  if (failures.length) {
    for (const f of failures) console.log(`FAILED: ${f}`);
    process.exit(1);
  }
  console.log('passed');
}

main().catch((error) => {
  console.log(`FAILED: ${error.message}`);
  process.exit(1);
});
