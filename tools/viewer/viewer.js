// handrig's browser viewer, served by `handrig serve` (every file embedded in the binary; no CDN).
// Lists the server's models (GET models), loads one with three.js (GLTFLoader + DRACOLoader,
// decoder from the embedded copy), shows its landmarks (the scene extras), plays a take's clip
// (AnimationMixer) or copies the live pose stream (GET live, Server-Sent Events) into the bones.
// Query: ?model=NAME | ?take=NAME, &live=0|1, &rate=HZ, &res=playback|full, &landmarks=1, &labels=1,
// &aa=0|1 (multisampling; default: off on software WebGL).
// window.handrigViewer is the hook automation reads (tests/web/serve_check.mjs).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';

const HISTORY = 500;  // bounded ring of applied poses kept for automation
const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);
const ui = {
  model: $('model'), landmarks: $('landmarks'), labels: $('labels'), skeleton: $('skeleton'),
  follow: $('follow'), liveRow: $('live-row'), live: $('live'),
  takeRow: $('take-row'), play: $('play'), scrub: $('scrub'), takeTime: $('take-time'), status: $('status'),
};

// ---- the automation hook ------------------------------------------------------------------
let current = null;  // {entry, url, root, mesh, bones, restQ, restP, landmarks: [], labels: [], helper, mixer, action}
const readBack = (key) => (current ? current.bones.map((b) => b[key].toArray()) : []);
const hook = {
  ready: false,        // the model is loaded and a frame with it was rendered
  error: null,         // what went wrong (string), else null
  model: null,         // the entry's name in GET /models
  kind: null,          // "model" | "take"
  url: null,           // the .glb loaded (the playback copy when there is one, unless res=full)
  skinnedMesh: false,
  vertices: 0,
  boneNames: [],       // skin order (mesh.skeleton.bones)
  boneRotations: () => readBack('quaternion'),  // [[x,y,z,w], ...] read from the bone objects, skin order
  bonePositions: () => readBack('position'),    // [[x,y,z], ...] node-local, metres
  restRotations: () => (current ? current.restQ.map((q) => q.toArray()) : []),
  poses: 0,            // live poses copied into the bones
  lastPose: null,      // {seq, t, dropouts, rotations: [[x,y,z,w] x joints, as received, hello order]}
  history: [],         // last HISTORY {seq, rotations: read back from the bones right after applying, skin order}
  live: { available: false, enabled: false, connected: false, ended: false, state: 'off', url: null,
          rate_hz: null, received: 0, skipped: 0, dropouts: 0, rate: 0, hello: null, missingJoints: [] },
  landmarks: { count: 0, visible: false, joints: 0, tips: 0, roots: 0, maxJointErrorMm: null },
  take: null,          // {name, duration, playing, time, tracks}
  frames: 0,           // frames rendered
  webgl: null,         // the WebGL renderer string
  antialias: null,     // multisampling on (off by default on software WebGL)
  setLandmarksVisible: (v) => setLandmarksVisible(!!v),
  setLabelsVisible: (v) => { ui.labels.checked = !!v; updateLandmarkVisibility(); },
  setLive: (v) => setLive(!!v),
  setTakePlaying: (v) => setTakePlaying(!!v),
  seekTake: (t) => seekTake(t),
  drawnFraction: () => drawnFraction(),
};
window.handrigViewer = hook;

function fail(message) {
  hook.error = String(message);
  ui.status.textContent = hook.error;
  ui.status.classList.add('error');
}
window.addEventListener('error', (e) => fail(e.message || 'error'));
window.addEventListener('unhandledrejection', (e) => fail(e.reason?.message ?? String(e.reason)));

// ---- renderer, camera, lights ---------------------------------------------------------------
const view = $('view');
// Multisampling doubles the cost of a frame on software WebGL (SwiftShader, llvmpipe): off
// there unless ?aa=1; ?aa=0 turns it off anywhere.
function softwareWebgl() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return false;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(name);
}
const antialias = params.get('aa') === '1' || (params.get('aa') !== '0' && !softwareWebgl());
const renderer = new THREE.WebGLRenderer({ antialias });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(view.clientWidth, view.clientHeight);
view.appendChild(renderer.domElement);
const labelRenderer = new CSS2DRenderer();
labelRenderer.setSize(view.clientWidth, view.clientHeight);
Object.assign(labelRenderer.domElement.style, { position: 'absolute', top: '0', left: '0', pointerEvents: 'none' });
view.appendChild(labelRenderer.domElement);
{
  const gl = renderer.getContext();
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  hook.webgl = gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER);
  hook.antialias = antialias;
}

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1d2127);
const camera = new THREE.PerspectiveCamera(35, view.clientWidth / view.clientHeight, 0.001, 100);
camera.up.set(0, 0, 1);  // model space: z wrist -> fingertips, y out of the back of the hand
camera.position.set(0, 0.5, 0.1);
scene.add(camera);
scene.add(new THREE.HemisphereLight(0xf4f6ff, 0x4a4038, 1.1));
const key = new THREE.DirectionalLight(0xffffff, 2.6);
key.position.set(0.4, 0.6, 1);  // camera space: above right of the eye
camera.add(key);
const fill = new THREE.DirectionalLight(0xc8d4ff, 0.6);
fill.position.set(-1, -0.3, 0.2);
camera.add(fill);

const controls = new OrbitControls(camera, renderer.domElement);
let needsRender = true;
const invalidate = () => { needsRender = true; };
controls.addEventListener('change', invalidate);

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  if (!w || !h) return;
  renderer.setSize(w, h);
  labelRenderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  invalidate();
}
window.addEventListener('resize', resize);

const draco = new DRACOLoader();
draco.setDecoderPath('viewer/three/examples/jsm/libs/draco/gltf/');
const loader = new GLTFLoader();
loader.setDRACOLoader(draco);

// ---- models -----------------------------------------------------------------------------------
let catalog = { models: [], live: null };
let loadToken = 0;

async function fetchJson(url) {
  const r = await fetch(url, { cache: 'no-store' });
  if (!r.ok) throw new Error(`GET ${url}: ${r.status} ${r.statusText}`);
  return r.json();
}

function entryUrl(entry) {
  const wantFull = params.get('res') === 'full';
  return !wantFull && entry.playback?.url ? entry.playback.url : entry.url;
}

function disposeCurrent() {
  if (!current) return;
  disconnectLive();
  current.mixer?.stopAllAction();
  for (const label of current.labels) label.element.remove();
  if (current.helper) { scene.remove(current.helper); current.helper.dispose(); }
  scene.remove(current.root);
  current.root.traverse((o) => {
    o.geometry?.dispose();
    for (const m of [o.material].flat()) {
      if (!m) continue;
      for (const v of Object.values(m)) if (v?.isTexture) v.dispose();
      m.dispose();
    }
  });
  current = null;
}

async function loadEntry(entry) {
  const token = ++loadToken;
  hook.ready = false;
  hook.error = null;
  ui.status.classList.remove('error');
  disposeCurrent();
  Object.assign(hook, { model: entry.name, kind: entry.kind ?? 'model', url: entryUrl(entry), skinnedMesh: false,
                        vertices: 0, boneNames: [], poses: 0, lastPose: null, history: [], take: null });
  hook.landmarks = { count: 0, visible: ui.landmarks.checked, joints: 0, tips: 0, roots: 0, maxJointErrorMm: null };
  ui.status.textContent = `loading ${entry.name}…`;
  const gltf = await loader.loadAsync(new URL(hook.url, document.baseURI).href, (e) => {
    if (token === loadToken && e.total) ui.status.textContent = `loading ${entry.name}… ${Math.round((100 * e.loaded) / e.total)} %`;
  });
  if (token !== loadToken) return;  // another model was picked meanwhile

  const root = gltf.scene;
  scene.add(root);
  root.updateMatrixWorld(true);
  // A large model is one mesh of several primitives (handrig's parts): a SkinnedMesh each, one skeleton.
  const meshes = [];
  root.traverse((o) => { if (o.isSkinnedMesh) meshes.push(o); });
  const mesh = meshes[0] ?? null;
  const bones = mesh ? mesh.skeleton.bones : [];
  meshes.forEach((m) => { m.frustumCulled = false; });  // the bones move them away from their rest bounds
  current = { entry, url: hook.url, root, mesh, bones, labels: [], landmarks: [],
              restQ: bones.map((b) => b.quaternion.clone()), restP: bones.map((b) => b.position.clone()) };
  hook.skinnedMesh = !!mesh;
  hook.vertices = meshes.reduce((sum, m) => sum + m.geometry.attributes.position.count, 0);
  hook.boneNames = bones.map((b) => b.name);
  if (!mesh) fail(`${entry.name}: no skinned mesh in ${hook.url}`);

  current.helper = new THREE.SkeletonHelper(root);
  current.helper.visible = ui.skeleton.checked;
  scene.add(current.helper);
  buildLandmarks(root.userData ?? {});
  frameCamera(root);

  // A take: its clip drives the joint nodes.
  const clip = gltf.animations[0];
  ui.takeRow.hidden = !clip;
  if (clip) {
    current.mixer = new THREE.AnimationMixer(root);
    current.action = current.mixer.clipAction(clip);
    current.action.play();
    hook.take = { name: entry.name, clip: clip.name, duration: clip.duration, tracks: clip.tracks.length,
                  playing: true, time: 0 };
    ui.play.textContent = 'pause';
  }

  // Live: offered when the server's live source drives this model.
  const live = catalog.live;
  hook.live.available = !!live && live.model === entry.name && !clip;
  ui.liveRow.hidden = !hook.live.available;
  ui.live.checked = hook.live.available && params.get('live') !== '0';
  setLive(ui.live.checked);
  if (!hook.live.available && params.get('live') === '1') {
    hook.live.state = catalog.live ? `the live source drives ${catalog.live.model}` : 'no live source';
  }
  updateStatus();
  invalidate();
}

function frameCamera(root) {
  const box = new THREE.Box3().setFromObject(root);
  if (box.isEmpty()) return;
  const center = box.getCenter(new THREE.Vector3());
  const radius = box.getSize(new THREE.Vector3()).length() / 2;
  const dist = (radius / Math.sin(THREE.MathUtils.degToRad(camera.fov) / 2)) * 1.05;
  // From the back of the hand (+y), a little from the wrist side: fingers point up the screen.
  const dir = new THREE.Vector3(0.15, 1, -0.25).normalize();
  camera.position.copy(center).addScaledVector(dir, dist);
  camera.near = dist / 100;
  camera.far = dist * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
  current.radius = radius;
  // Follow: a point fixed in the wrist's frame (the rest pose's centre), so that a pose that
  // moves the whole hand (live and take wrist poses are in the sensors' frame, often tens of
  // centimetres from the model's origin) keeps it in view; the user's orbit is kept.
  const wrist = current.bones.find((b) => b.name === 'wrist') ?? current.bones[0];
  if (wrist) current.follow = { bone: wrist, local: wrist.worldToLocal(center.clone()), last: center.clone() };
}

const followNow = new THREE.Vector3();
function follow() {
  const f = current?.follow;
  if (!f) return;
  f.bone.updateWorldMatrix(true, false);
  followNow.copy(f.local).applyMatrix4(f.bone.matrixWorld);
  if (ui.follow.checked && followNow.distanceToSquared(f.last) > 1e-12) {
    const delta = followNow.clone().sub(f.last);
    camera.position.add(delta);
    controls.target.add(delta);
    controls.update();
  }
  f.last.copy(followNow);
}

// ---- landmarks: the scene extras, in the scan's frame and units ----------------------------
// Model space is the paper frame in metres with its origin at the wrist joint (docs/rig.md):
// model = (to_paper_frame * p - to_paper_frame * wrist) / 1000. Without to_paper_frame: p * unit.
function landmarkTransform(extras) {
  const unit = { mm: 0.001, cm: 0.01, m: 1 }[extras.units] ?? 0.001;
  const m = extras.to_paper_frame;
  if (Array.isArray(m) && m.length === 16 && Array.isArray(extras.joints?.wrist)) {
    const toPaper = new THREE.Matrix4().set(...m);  // row-major, input -> paper frame in mm
    const origin = new THREE.Vector3(...extras.joints.wrist).applyMatrix4(toPaper);
    return (p) => new THREE.Vector3(...p).applyMatrix4(toPaper).sub(origin).multiplyScalar(0.001);
  }
  return (p) => new THREE.Vector3(...p).multiplyScalar(unit);
}

const FINGER_BONE = { thumb: 'thumb', index: 'index-finger', middle: 'middle-finger', ring: 'ring-finger',
                      little: 'pinky-finger', pinky: 'pinky-finger' };

function buildLandmarks(extras) {
  const { root, bones } = current;
  const byName = new Map(bones.map((b) => [b.name, b]));
  const toModel = landmarkTransform(extras);
  const r = (current.radius ?? 0.1) * 0.022;
  const geometry = new THREE.SphereGeometry(r, 16, 12);
  const material = (color) => new THREE.MeshBasicMaterial({ color, depthTest: false, transparent: true, opacity: 0.9 });
  const colors = { joint: material(0x4fc3f7), tip: material(0xffb74d), root: material(0x81c784) };
  const rootWorld = root.matrixWorld.clone();  // model space -> world (identity here)
  let maxError = null;
  const add = (kind, p, boneName, label) => {
    const bone = byName.get(boneName) ?? root;
    const model = toModel(p);
    const sphere = new THREE.Mesh(geometry, colors[kind]);
    sphere.renderOrder = 10;
    sphere.name = `landmark:${kind}:${label}`;
    // Attached to its bone so that it follows the pose; placed at the rest pose.
    const world = model.clone().applyMatrix4(rootWorld);
    sphere.position.copy(bone.worldToLocal(world));
    sphere.visible = ui.landmarks.checked;
    bone.add(sphere);
    current.landmarks.push(sphere);
    if (kind !== 'tip') {
      const div = document.createElement('div');
      div.className = 'landmark-label';
      div.textContent = label;
      const css = new CSS2DObject(div);
      css.center.set(-0.1, 0.5);
      css.visible = false;
      sphere.add(css);
      current.labels.push(css);
    }
    hook.landmarks[kind === 'joint' ? 'joints' : kind === 'tip' ? 'tips' : 'roots']++;
    return model;
  };
  for (const [name, p] of Object.entries(extras.joints ?? {})) {
    if (!Array.isArray(p) || p.length !== 3) continue;
    const model = add('joint', p, name, name);
    const bone = byName.get(name);
    if (bone) {  // where the rig put the joint, against where the landmark says it is
      const boneModel = bone.getWorldPosition(new THREE.Vector3()).applyMatrix4(root.matrixWorld.clone().invert());
      const e = boneModel.distanceTo(model) * 1000;
      maxError = Math.max(maxError ?? 0, e);
    }
  }
  const seenRoots = new Set();
  for (const [finger, f] of Object.entries(extras.fingers ?? {})) {
    const prefix = FINGER_BONE[finger] ?? finger;
    if (Array.isArray(f?.tip)) add('tip', f.tip, `${prefix}-tip`, `${finger} tip`);
    (f?.roots ?? []).forEach((p, i) => {
      const key = JSON.stringify(p);
      if (!Array.isArray(p) || seenRoots.has(key)) return;  // neighbouring fingers share a root
      seenRoots.add(key);
      add('root', p, `${prefix}-metacarpal`, `${finger} root ${i ? 'ulnar' : 'radial'}`);
    });
  }
  hook.landmarks.count = current.landmarks.length;
  hook.landmarks.maxJointErrorMm = maxError;
  ui.landmarks.disabled = !hook.landmarks.count;
  updateLandmarkVisibility();
}

function setLandmarksVisible(v) {
  ui.landmarks.checked = v;
  updateLandmarkVisibility();
}

function updateLandmarkVisibility() {
  const v = ui.landmarks.checked, labels = v && ui.labels.checked;
  hook.landmarks.visible = v;
  if (!current) return;
  for (const s of current.landmarks) s.visible = v;
  for (const l of current.labels) l.visible = labels;
  labelRenderer.domElement.style.display = labels ? '' : 'none';
  invalidate();
}

// ---- live pose stream (Server-Sent Events) ----------------------------------------------------
let source = null;
let liveBones = [];    // hello's joint order -> bone objects
let pending = null;    // the newest pose event not yet applied: {data, seq}
let lastSeq = -1;

function disconnectLive() {
  if (source) source.close();
  source = null;
  pending = null;
  Object.assign(hook.live, { enabled: false, connected: false, state: 'off' });
}

function setLive(on) {
  disconnectLive();
  ui.live.checked = on && hook.live.available;
  if (!ui.live.checked || !current) return;
  const url = new URL(catalog.live.url, document.baseURI);
  const rate = params.get('rate');
  if (rate) url.searchParams.set('rate', rate);
  Object.assign(hook.live, { enabled: true, ended: false, state: 'connecting', url: url.href, received: 0, skipped: 0 });
  const es = new EventSource(url.href);
  source = es;
  es.addEventListener('hello', (e) => {
    if (source !== es) return;
    const hello = JSON.parse(e.data);
    const byName = new Map(current.bones.map((b) => [b.name, b]));
    liveBones = (hello.joints ?? []).map((n) => byName.get(n) ?? null);
    hook.live.missingJoints = (hello.joints ?? []).filter((n, i) => !liveBones[i]);
    Object.assign(hook.live, { hello, connected: true, state: 'live', rate_hz: hello.rate_hz ?? null });
    if (hello.model && hello.model !== hook.model) hook.live.state = `live (stream is for ${hello.model})`;
    lastSeq = -1;  // a new connection (or a restarted server) numbers from its own start
  });
  es.addEventListener('pose', (e) => {
    if (source !== es) return;
    hook.live.received++;
    if (pending) hook.live.skipped++;  // only the newest pose is applied at the next frame
    pending = { data: e.data };
  });
  es.addEventListener('end', () => {
    if (source !== es) return;
    Object.assign(hook.live, { ended: true, connected: false, state: 'source ended' });
    es.close();  // else EventSource would reconnect and replay
  });
  es.onopen = () => { if (source === es && !hook.live.connected) hook.live.state = 'connected'; };
  es.onerror = () => {
    if (source !== es || hook.live.ended) return;
    hook.live.connected = false;
    hook.live.state = es.readyState === EventSource.CLOSED ? 'live unavailable' : 'disconnected, reconnecting…';
  };
}

function applyPose(p) {
  if (!liveBones.length || !(p.seq > lastSeq)) return;
  lastSeq = p.seq;
  const T = p.translations ?? [], R = p.rotations ?? [];
  const rotations = [];
  for (let i = 0; i < liveBones.length; ++i) {
    const bone = liveBones[i];
    rotations.push([R[4 * i], R[4 * i + 1], R[4 * i + 2], R[4 * i + 3]]);
    if (!bone) continue;
    if (T.length >= 3 * (i + 1)) bone.position.set(T[3 * i], T[3 * i + 1], T[3 * i + 2]);
    if (R.length >= 4 * (i + 1)) bone.quaternion.set(R[4 * i], R[4 * i + 1], R[4 * i + 2], R[4 * i + 3]);
  }
  hook.poses++;
  hook.live.dropouts = p.dropouts ?? hook.live.dropouts;
  hook.lastPose = { seq: p.seq, t: p.t, dropouts: p.dropouts, rotations };
  hook.history.push({ seq: p.seq, rotations: hook.boneRotations() });
  if (hook.history.length > HISTORY) hook.history.splice(0, hook.history.length - HISTORY);
  invalidate();
}

function restPose() {
  if (!current) return;
  current.bones.forEach((b, i) => { b.quaternion.copy(current.restQ[i]); b.position.copy(current.restP[i]); });
  invalidate();
}

// ---- take playback --------------------------------------------------------------------------
function setTakePlaying(on) {
  if (!current?.action) return;
  current.action.paused = !on;
  hook.take.playing = on;
  ui.play.textContent = on ? 'pause' : 'play';
}

function seekTake(t) {
  if (!current?.action) return;
  current.action.time = Math.min(Math.max(+t, 0), hook.take.duration);
  current.mixer.update(0);
  hook.take.time = current.action.time;
  invalidate();
}

// ---- drawing check for automation: how much of a small off-screen frame the model covers ----
function drawnFraction() {
  const size = 128;
  const target = new THREE.WebGLRenderTarget(size, size);
  const background = scene.background, clear = renderer.getClearColor(new THREE.Color()), alpha = renderer.getClearAlpha();
  scene.background = null;
  renderer.setClearColor(0x000000, 0);
  renderer.setRenderTarget(target);
  renderer.render(scene, camera);
  const pixels = new Uint8Array(size * size * 4);
  renderer.readRenderTargetPixels(target, 0, 0, size, size, pixels);
  renderer.setRenderTarget(null);
  renderer.setClearColor(clear, alpha);
  scene.background = background;
  target.dispose();
  let drawn = 0;
  for (let i = 3; i < pixels.length; i += 4) if (pixels[i] > 0) drawn++;
  invalidate();
  return drawn / (size * size);
}

// ---- frame loop: render only when something changed ---------------------------------------
let lastTime = performance.now(), lastStatus = 0, rateMark = { time: performance.now(), received: 0 };
function frame(now) {
  requestAnimationFrame(frame);
  const dt = Math.min((now - lastTime) / 1000, 0.5);  // real time, but no leap after a hidden tab
  lastTime = now;
  if (pending) {
    const p = pending;
    pending = null;
    applyPose(JSON.parse(p.data));
  }
  if (current?.mixer && hook.take?.playing) {
    current.mixer.update(dt);
    hook.take.time = current.action.time;
    invalidate();
  }
  if (needsRender) {
    needsRender = false;
    follow();
    renderer.render(scene, camera);
    if (ui.labels.checked && ui.landmarks.checked) labelRenderer.render(scene, camera);
    hook.frames++;
    if (current && !hook.ready && !hook.error) hook.ready = true;
  }
  if (now - lastStatus > 250) {
    lastStatus = now;
    if (now - rateMark.time >= 1000) {
      hook.live.rate = ((hook.live.received - rateMark.received) * 1000) / (now - rateMark.time);
      rateMark = { time: now, received: hook.live.received };
    }
    updateStatus();
  }
}

function updateStatus() {
  if (hook.error || !current) return;
  const lines = [`${hook.model}${hook.url !== current.entry.url ? ' (playback copy)' : ''} · ${hook.vertices.toLocaleString('en')} vertices · ${hook.boneNames.length} bones`];
  if (hook.landmarks.count) lines[0] += ` · ${hook.landmarks.count} landmarks`;
  const L = hook.live;
  if (L.enabled || L.ended) {
    const rate = L.rate_hz ? ` of ${L.rate_hz} Hz` : '';
    lines.push(`live: ${L.state} · ${L.received} poses received (${L.rate.toFixed(1)}/s${rate}), ${hook.poses} shown · ${L.dropouts} dropouts`);
  } else if (L.state !== 'off') {
    lines.push(L.state);
  }
  if (hook.take) {
    const t = `${hook.take.time.toFixed(2)} / ${hook.take.duration.toFixed(2)} s`;
    ui.takeTime.textContent = t;
    if (document.activeElement !== ui.scrub) ui.scrub.value = hook.take.duration ? hook.take.time / hook.take.duration : 0;
    lines.push(`take: ${hook.take.playing ? 'playing' : 'paused'} ${t}`);
  }
  const text = lines.join('\n');
  if (ui.status.textContent !== text) ui.status.textContent = text;
}

// ---- panel --------------------------------------------------------------------------------------
ui.landmarks.checked = params.get('landmarks') === '1';
ui.labels.checked = params.get('labels') === '1';
ui.landmarks.addEventListener('change', updateLandmarkVisibility);
ui.labels.addEventListener('change', updateLandmarkVisibility);
ui.skeleton.addEventListener('change', () => { if (current?.helper) current.helper.visible = ui.skeleton.checked; invalidate(); });
ui.live.addEventListener('change', () => {
  params.set('live', ui.live.checked ? '1' : '0');
  history.replaceState(null, '', `?${params}`);
  setLive(ui.live.checked);
  if (!ui.live.checked) restPose();
});
ui.play.addEventListener('click', () => setTakePlaying(!hook.take?.playing));
ui.scrub.addEventListener('input', () => { if (hook.take) { setTakePlaying(false); seekTake(+ui.scrub.value * hook.take.duration); } });
ui.model.addEventListener('change', () => {
  const entry = catalog.models[+ui.model.value];
  params.delete('model');
  params.delete('take');
  params.set(entry.kind === 'take' ? 'take' : 'model', entry.name);
  history.replaceState(null, '', `?${params}`);
  loadEntry(entry).catch((e) => fail(`${entry.name}: ${e.message ?? e}`));
});

async function start() {
  catalog = await fetchJson('models');
  const models = catalog.models ?? [];
  const groups = { model: [], take: [] };
  models.forEach((m, i) => (groups[m.kind === 'take' ? 'take' : 'model']).push([m, i]));
  for (const [kind, list] of Object.entries(groups)) {
    if (!list.length) continue;
    const group = document.createElement('optgroup');
    group.label = kind === 'take' ? 'takes' : 'models';
    for (const [m, i] of list) {
      const option = new Option(m.name + (catalog.live?.model === m.name ? ' (live)' : ''), String(i));
      group.appendChild(option);
    }
    ui.model.appendChild(group);
  }
  if (!models.length) throw new Error('the server lists no models');
  const byName = (kind, name) => models.findIndex((m) => m.name === name && (kind === 'take') === (m.kind === 'take'));
  let index = 0;
  if (params.get('take')) {
    index = byName('take', params.get('take'));
    if (index < 0) throw new Error(`no take named '${params.get('take')}'`);
  } else if (params.get('model')) {
    index = models.findIndex((m) => m.name === params.get('model'));
    if (index < 0) throw new Error(`no model named '${params.get('model')}'`);
  } else if (catalog.live) {
    index = Math.max(0, models.findIndex((m) => m.name === catalog.live.model));
  }
  ui.model.value = String(index);
  await loadEntry(models[index]);
}

resize();
requestAnimationFrame(frame);
start().catch((e) => fail(e.message ?? String(e)));
