// SPDX-License-Identifier: MIT
// s3gaze viewer: plays an s3gaze animation JSON (format "s3gaze-animation", version 1) with
// three.js: simple heads with visible eyes, gaze rays, hotspots, a timeline with a cursor and
// seeking, optional audio. Conventions as docs/output-formats.md: right-handed, Y up,
// characters face local +Z; head R = Ry(yaw) Rx(pitch) Rz(roll) (three.js Euler order 'YXZ'),
// eyes R = Ry(yaw) Rx(pitch). Angles in the file are degrees.
//
// What is shown: the animation embedded in the page (s3gaze animate -o OUT.html), unless the
// query string names another (viewer.html?anim=URL&audio=URL; fetched, so the page must be
// served over http: browsers block fetches from file://), or the file pickers / drag and
// drop load one (they always replace what is shown). Hotspots are drawn with their names, a
// moving one with its path; the camera frames agents and hotspots; the mouse orbits (left
// button), pans (right) and zooms (wheel).
//
// window.s3gaze is the page's test/automation interface (see tests/viewer/viewer_test.mjs):
//   ready, error, load(json), seek(t), play(), pause(), time(), duration(), agents(),
//   shownHead(i) / shownEyes(i): the rotation the scene graph shows, read back from the
//   three.js objects and decomposed to degrees, and expectedHead(i, t): the file's value.
import {
  Scene, PerspectiveCamera, WebGLRenderer, Color, Group, Mesh, SphereGeometry, ConeGeometry,
  MeshStandardMaterial, HemisphereLight, DirectionalLight, BufferGeometry,
  Float32BufferAttribute, LineBasicMaterial, Line, Vector3, Euler, Quaternion, GridHelper,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const DEG = Math.PI / 180;
const AGENT_COLORS = [0x4fc3f7, 0xf06292, 0x81c784, 0xffb74d, 0xba68c8, 0x4db6ac];
const $ = (id) => document.getElementById(id);

const api = {
  ready: false, error: null, webgl: false,
  anim: null,
  load: (j) => load(j),
  seek: (t) => { seek(t); renderOnce(); },
  play: () => play(), pause: () => pause(),
  time: () => state.t, duration: () => (state.anim ? state.anim.frame_count / state.anim.fps : 0),
  agents: () => (state.anim ? state.anim.agents.map((a) => a.name) : []),
  shownHead: (i) => shownAngles(state.views[i].head, 'YXZ'),
  shownEyes: (i) => ({ left: shownAngles(state.views[i].eyeL, 'YXZ'), right: shownAngles(state.views[i].eyeR, 'YXZ') }),
  // upper-lid rotation shown (degrees down from the level-gaze lid) of the left and right eye
  shownLids: (i) => state.views[i].lids.map((l) => l.rotation.x / DEG),
  expectedHead: (i, t) => { const s = sample(state.anim.agents[i], t); return { pitch: s.head[0], yaw: s.head[1], roll: s.head[2] }; },
  frameAt: (t) => frameIndex(t),
  source: () => state.source,
  camera: () => ({ position: camera.position.toArray(), target: controls ? controls.target.toArray() : null }),
  hotspotNames: () => state.hotspots.map((h) => h.h.name),
  hotspotPathPoints: (i) => (state.hotspots[i].path ? state.hotspots[i].path.geometry.attributes.position.count : 0),
  inView: (p) => { _p.set(...p).project(camera); return Math.abs(_p.x) <= 1 && Math.abs(_p.y) <= 1 && _p.z < 1; },
  audioTracks: () => state.audio.map((a) => ({ src: a.currentSrc || a.src, readyState: a.readyState, duration: a.duration, error: a.error ? a.error.code : 0 })),
};
window.s3gaze = api;

const state = { source: '', anim: null, t: 0, playing: false, views: [], hotspots: [], audio: [], lastNow: 0, speed: 1, rays: true };

// ---------------------------------------------------------------- three.js scene
const stage = $('stage');
const scene = new Scene();
scene.background = new Color(0x1d2024);
const camera = new PerspectiveCamera(40, 1, 0.01, 100);
camera.position.set(0, 2.2, 3.5);
let renderer = null;
try {
  renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
  stage.insertBefore(renderer.domElement, stage.firstChild);
  api.webgl = true;
} catch (e) {
  renderer = null;
  $('msg').textContent = 'WebGL is not available: ' + e.message + ' (the timeline still works)';
}
const controls = renderer ? new OrbitControls(camera, renderer.domElement) : null;
if (controls) controls.addEventListener('change', () => renderOnce());
if (controls) controls.addEventListener('start', () => { state.userCamera = true; });
scene.add(new HemisphereLight(0xffffff, 0x404050, 1.6));
const sun = new DirectionalLight(0xffffff, 1.6);
sun.position.set(2, 4, 3);
scene.add(sun);
const grid = new GridHelper(6, 12, 0x555a60, 0x383c42);
scene.add(grid);

const sphere = new SphereGeometry(1, 32, 20);
const cone = new ConeGeometry(1, 1, 16);
const matSkin = new MeshStandardMaterial({ color: 0xd9ad8c, roughness: 0.75 });
const matWhite = new MeshStandardMaterial({ color: 0xf4f4f4, roughness: 0.3 });
const matPupil = new MeshStandardMaterial({ color: 0x111318, roughness: 0.3 });
const matLid = new MeshStandardMaterial({ color: 0xc99878, roughness: 0.7 });
// Eyelids (motion/eyelid.hpp): spherical caps just outside the eyeball, in the head's frame.
// The upper lid's margin sits 25 deg above the eye's centre at level gaze and turns down by
// closure x 50 deg (closure = the frame's "lid": 1 meets the lower lid, whose margin is fixed
// 25 deg below the centre; negative = raised).
const LID_MARGIN_DEG = 25, LID_CLOSE_DEG = 50;
const upperLidGeom = new SphereGeometry(1, 32, 12, 0, 2 * Math.PI, 0, (90 - LID_MARGIN_DEG) * DEG);
const lowerLidGeom = new SphereGeometry(1, 32, 12, 0, 2 * Math.PI, (90 + LID_MARGIN_DEG) * DEG, (90 - LID_MARGIN_DEG) * DEG);
// The lid law for files without "lid" (as the library's set_lids: down 1:1, up 0.8:1, closed at 50 deg).
function lidFromLaw(pitchDeg, blink) {
  const g = pitchDeg >= 0 ? Math.min(1, pitchDeg / LID_CLOSE_DEG) : Math.max(-0.8 * 35 / LID_CLOSE_DEG, 0.8 * pitchDeg / LID_CLOSE_DEG);
  const b = Math.max(0, Math.min(1, blink));
  return g + (1 - g) * b;
}
const matHot = new MeshStandardMaterial({ color: 0xffd54f, emissive: 0x5a4500 });

function makeAgent(a, i) {
  const color = AGENT_COLORS[i % AGENT_COLORS.length];
  const root = new Group();                      // head rotation centre, facing applied
  root.position.set(...(a.position || [0, 1.6, 0]));
  root.rotation.set(0, (a.facing_yaw_deg || 0) * DEG, 0, 'YXZ');
  scene.add(root);
  // body: a cone below the head, coloured per agent
  const body = new Mesh(cone, new MeshStandardMaterial({ color, roughness: 0.8 }));
  body.scale.set(0.2, 0.45, 0.14);
  body.position.set(0, -0.38, 0);
  body.rotation.x = Math.PI;
  root.add(body);
  const head = new Group();
  root.add(head);
  const skull = new Mesh(sphere, matSkin);
  skull.scale.set(0.075, 0.1, 0.085);
  skull.position.set(0, 0.02, 0);
  head.add(skull);
  const nose = new Mesh(cone, matSkin);
  nose.scale.set(0.014, 0.035, 0.014);
  nose.rotation.x = Math.PI / 2;
  nose.position.set(0, 0.0, 0.09);
  head.add(nose);
  const eyes = [], lids = [];
  for (const side of ['left', 'right']) {
    // the writer always gives the offsets; the fallback is io::eye_offset of the default rig
    const off = a[`eye_${side}_offset`] || [side === 'left' ? 0.0315 : -0.0315, 0.09, 0.08];
    const eye = new Group();
    eye.position.set(...off);
    const ball = new Mesh(sphere, matWhite);
    ball.scale.setScalar(0.013);
    eye.add(ball);
    const pupil = new Mesh(sphere, matPupil);
    pupil.scale.set(0.0055, 0.0055, 0.003);
    pupil.position.set(0, 0, 0.0115);
    eye.add(pupil);
    head.add(eye);
    eyes.push(eye);
    const lidPivot = new Group();  // at the eye's centre, does not turn with the eye
    lidPivot.position.set(...off);
    const upper = new Mesh(upperLidGeom, matLid);
    upper.scale.setScalar(0.0152);
    const lower = new Mesh(lowerLidGeom, matLid);
    lower.scale.setScalar(0.0150);
    const upperPivot = new Group();
    upperPivot.add(upper);
    lidPivot.add(upperPivot, lower);
    head.add(lidPivot);
    lids.push(upperPivot);
  }
  // gaze rays: one per eye, drawn in world space
  const rays = eyes.map(() => {
    const g = new BufferGeometry();
    g.setAttribute('position', new Float32BufferAttribute(new Float32Array(6), 3));
    const line = new Line(g, new LineBasicMaterial({ color }));
    line.frustumCulled = false;
    scene.add(line);
    return line;
  });
  const label = document.createElement('div');
  label.className = 'label';
  label.style.color = '#' + color.toString(16).padStart(6, '0');
  label.textContent = a.name;
  $('labels').appendChild(label);
  return { root, head, eyeL: eyes[0], eyeR: eyes[1], lids, rays, label, color };
}

function makeHotspot(h) {
  const m = new Mesh(sphere, matHot);
  m.scale.setScalar(0.04);
  scene.add(m);
  // a moving hotspot: its path as a line through every frame's position
  let path = null;
  if (h.positions && h.positions.length > 1) {
    const g = new BufferGeometry();
    g.setAttribute('position', new Float32BufferAttribute(new Float32Array(h.positions.flat()), 3));
    path = new Line(g, new LineBasicMaterial({ color: 0xffd54f, transparent: true, opacity: 0.55 }));
    path.frustumCulled = false;
    scene.add(path);
  }
  const label = document.createElement('div');
  label.className = 'label hotspot';
  label.textContent = h.name;
  $('labels').appendChild(label);
  return { mesh: m, label, h, path };
}

function clearScene() {
  for (const v of state.views) {
    scene.remove(v.root);
    for (const r of v.rays) scene.remove(r);
    v.label.remove();
  }
  for (const h of state.hotspots) {
    scene.remove(h.mesh);
    if (h.path) scene.remove(h.path);
    h.label.remove();
  }
  for (const a of state.audio) a.pause();
  state.views = [];
  state.hotspots = [];
  state.audio = [];
}

// ---------------------------------------------------------------- data
function checkAnimation(j) {
  if (!j || j.format !== 's3gaze-animation') throw new Error('not an s3gaze animation (format must be "s3gaze-animation")');
  if (j.version !== 1) throw new Error('unsupported version ' + j.version + ' (this viewer reads version 1)');
  if (!(j.fps > 0)) throw new Error('fps must be > 0');
  if (!Array.isArray(j.agents) || j.agents.length === 0) throw new Error('no agents');
  for (const a of j.agents) {
    for (const k of ['head', 'eye_left', 'eye_right', 'look_at', 'state', 'p_avert', 'blink', 'target']) {
      if (!Array.isArray(a[k]) || a[k].length !== j.frame_count) throw new Error(`agent ${a.name}: "${k}" must have frame_count entries`);
    }
  }
}

function frameIndex(t) {
  const a = state.anim;
  return Math.max(0, Math.min(a.frame_count - 1, Math.floor(t * a.fps + 1e-6)));
}
const lerp = (x, y, u) => x + (y - x) * u;
const lerpArr = (p, q, u) => p.map((v, i) => lerp(v, q[i], u));
// Linear interpolation between frames k = floor(t * fps) and k + 1 (held at the last frame).
function sample(a, t) {
  const an = state.anim;
  const x = Math.max(0, Math.min(an.frame_count - 1, t * an.fps));
  const k = Math.min(an.frame_count - 1, Math.floor(x + 1e-6));
  const k1 = Math.min(an.frame_count - 1, k + 1);
  const u = k1 === k ? 0 : Math.max(0, x - k);
  return {
    k,
    head: lerpArr(a.head[k], a.head[k1], u),
    eyeL: lerpArr(a.eye_left[k], a.eye_left[k1], u),
    eyeR: lerpArr(a.eye_right[k], a.eye_right[k1], u),
    lookAt: lerpArr(a.look_at[k], a.look_at[k1], u),
    state: a.state[k], p: a.p_avert[k], blink: lerp(a.blink[k], a.blink[k1], u), target: a.target[k],
    speech: a.speech ? a.speech[k] : 0,
    lid: a.lid ? lerpArr(a.lid[k], a.lid[k1], u)
      : [0, 1].map((e) => lidFromLaw(lerp((e ? a.eye_right : a.eye_left)[k][0], (e ? a.eye_right : a.eye_left)[k1][0], u),
                                     lerp(a.blink[k], a.blink[k1], u))),
  };
}

const _e = new Euler();
const _q = new Quaternion();
function shownAngles(obj, order) {
  _e.setFromQuaternion(obj.quaternion, order);
  return { pitch: _e.x / DEG, yaw: _e.y / DEG, roll: _e.z / DEG };
}

function load(j, source = 'file', audioOverride = null) {
  try {
    checkAnimation(j);
  } catch (e) {
    api.error = e.message;
    $('msg').textContent = 'Cannot load: ' + e.message;
    throw e;
  }
  clearScene();
  state.userCamera = false;
  state.anim = j;
  api.anim = j;
  api.error = null;
  state.views = j.agents.map((a, i) => makeAgent(a, i));
  state.hotspots = (j.hotspots || []).map(makeHotspot);
  $('title').textContent = 's3gaze: ' + j.agents.map((a) => a.name).join(', ');
  $('msg').textContent = renderer ? '' : $('msg').textContent;
  // audio: the mixed track and/or per-agent tracks, relative to this page
  const srcs = [];
  if (audioOverride) srcs.push(audioOverride);
  else if (j.audio) srcs.push(j.audio);
  else for (const a of j.agents) if (a.audio) srcs.push(a.audio);
  state.source = source;
  state.audio = srcs.map((s) => { const el = new Audio(); el.preload = 'auto'; el.src = s; return el; });
  frameCamera();
  seek(0);
  drawTimeline();
  api.ready = true;
  renderOnce();
}

function frameCamera() {
  // frame the agents and every hotspot position (a moving hotspot's whole path), seen from the
  // side the agents face on average (along +Z when they face each other), a little from
  // above: the nearest distance at which every point projects inside 85 % of the view
  const pts = state.anim.agents.map((a) => new Vector3(...(a.position || [0, 1.6, 0])));
  for (const h of state.anim.hotspots || []) for (const p of h.positions || []) pts.push(new Vector3(...p));
  const lo = new Vector3(Infinity, Infinity, Infinity), hi = new Vector3(-Infinity, -Infinity, -Infinity);
  for (const p of pts) { lo.min(p); hi.max(p); }
  const c = lo.clone().add(hi).multiplyScalar(0.5);
  const f = new Vector3();
  for (const a of state.anim.agents) { const y = (a.facing_yaw_deg || 0) * DEG; f.x += Math.sin(y); f.z += Math.cos(y); }
  if (f.length() < 0.3) f.set(0, 0, 1);
  f.normalize();
  const dir = f.clone().add(new Vector3(0, 0.38, 0)).normalize();
  const fits = (d) => {
    camera.position.copy(c).addScaledVector(dir, d);
    camera.lookAt(c);
    camera.updateMatrixWorld(true);
    for (const p of pts) {
      _p.copy(p).project(camera);
      if (!(_p.z < 1) || Math.abs(_p.x) > 0.85 || Math.abs(_p.y) > 0.85) return false;
    }
    return true;
  };
  let near = 0.6, far = 0.6;
  while (!fits(far) && far < 2000) far *= 2;
  for (let i = 0; i < 30; i++) { const m = 0.5 * (near + far); if (fits(m)) far = m; else near = m; }
  camera.near = Math.max(0.01, far / 300);
  camera.far = far * 10 + 10;
  camera.updateProjectionMatrix();
  fits(far);
  grid.position.set(c.x, 0, c.z);
  if (controls) { controls.target.copy(c); controls.update(); }
}

// ---------------------------------------------------------------- update
const _p = new Vector3(), _d = new Vector3(), _w = new Vector3();
function seek(t) {
  if (!state.anim) return;
  const dur = api.duration();
  state.t = Math.max(0, Math.min(dur, t));
  applyPose();
  for (const a of state.audio) { try { if (Math.abs(a.currentTime - state.t) > 0.05) a.currentTime = state.t; } catch (e) { /* not loaded */ } }
  updateText();
  drawTimeline();
}

function applyPose() {
  const an = state.anim;
  an.agents.forEach((a, i) => {
    const v = state.views[i];
    const s = sample(a, state.t);
    v.head.quaternion.setFromEuler(_e.set(s.head[0] * DEG, s.head[1] * DEG, s.head[2] * DEG, 'YXZ'));
    v.eyeL.quaternion.setFromEuler(_e.set(s.eyeL[0] * DEG, s.eyeL[1] * DEG, 0, 'YXZ'));
    v.eyeR.quaternion.setFromEuler(_e.set(s.eyeR[0] * DEG, s.eyeR[1] * DEG, 0, 'YXZ'));
    // lids: the upper lid turns down by closure x 50 deg (it includes the blink)
    v.lids.forEach((l, e) => { l.rotation.x = Math.max(-0.56, Math.min(1, s.lid[e])) * LID_CLOSE_DEG * DEG; });
    v.root.updateMatrixWorld(true);
    const look = new Vector3(...s.lookAt);
    [v.eyeL, v.eyeR].forEach((eye, k) => {
      eye.getWorldPosition(_p);
      _d.set(0, 0, 1).applyQuaternion(eye.getWorldQuaternion(_q));
      const len = Math.max(0.3, Math.min(4, _p.distanceTo(look)));
      _w.copy(_p).addScaledVector(_d, len);
      const pos = v.rays[k].geometry.attributes.position;
      pos.setXYZ(0, _p.x, _p.y, _p.z);
      pos.setXYZ(1, _w.x, _w.y, _w.z);
      pos.needsUpdate = true;
      v.rays[k].material.color.setHex(s.state ? 0xff9800 : v.color);
      v.rays[k].visible = state.rays;
    });
  });
  state.hotspots.forEach((h) => {
    const ps = h.h.positions;
    const p = ps.length === 1 ? ps[0] : ps[frameIndex(state.t)];
    h.mesh.position.set(...p);
  });
}

function updateText() {
  const an = state.anim;
  $('time').textContent = `${state.t.toFixed(2)} / ${api.duration().toFixed(2)} s  (frame ${frameIndex(state.t)})`;
  const lines = an.agents.map((a, i) => {
    const s = sample(a, state.t);
    const tn = s.target >= 0 && an.targets ? an.targets[s.target] : '-';
    return `${a.name.padEnd(10)} head yaw ${s.head[1].toFixed(1).padStart(6)}  pitch ${s.head[0].toFixed(1).padStart(6)}  ` +
      `${s.state ? 'AVERTED' : 'focus  '}  p=${s.p.toFixed(2)}  target ${tn}${s.speech >= 0.5 ? '  (speaking)' : ''}`;
  });
  $('info').textContent = lines.join('\n');
}

function placeLabels() {
  if (!state.anim) return;
  const w = stage.clientWidth, h = stage.clientHeight;
  const put = (el, p) => {
    _p.copy(p).project(camera);
    const vis = _p.z < 1;
    el.style.display = vis ? '' : 'none';
    el.style.left = ((_p.x + 1) / 2) * w + 'px';
    el.style.top = ((1 - _p.y) / 2) * h + 'px';
  };
  state.views.forEach((v) => { v.head.getWorldPosition(_w); _w.y += 0.14; put(v.label, _w); });
  state.hotspots.forEach((hs) => { _w.copy(hs.mesh.position); _w.y += 0.05; put(hs.label, _w); });
}

function resize() {
  const w = stage.clientWidth, h = stage.clientHeight;
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  if (renderer) renderer.setSize(w, h);
  if (state.anim && !state.userCamera) frameCamera();  // keep everything framed until the user moves the camera
  const c = $('tl');
  c.width = c.clientWidth * (window.devicePixelRatio || 1);
  c.height = c.clientHeight * (window.devicePixelRatio || 1);
  drawTimeline();
  renderOnce();
}

function renderOnce() {
  if (renderer) renderer.render(scene, camera);
  placeLabels();
}

// ---------------------------------------------------------------- timeline
function drawTimeline() {
  const c = $('tl');
  const g = c.getContext('2d');
  const W = c.width, H = c.height, dpr = window.devicePixelRatio || 1;
  g.clearRect(0, 0, W, H);
  if (!state.anim) return;
  const an = state.anim, n = an.frame_count, dur = api.duration() || 1;
  const left = 90 * dpr, right = 10 * dpr, plotW = W - left - right;
  const X = (t) => left + (plotW * t) / dur;
  const laneH = Math.min(40 * dpr, (H - 18 * dpr) / an.agents.length);
  g.font = `${11 * dpr}px sans-serif`;
  an.agents.forEach((a, i) => {
    const y0 = 4 * dpr + i * laneH;
    const col = '#' + AGENT_COLORS[i % AGENT_COLORS.length].toString(16).padStart(6, '0');
    g.fillStyle = col;
    g.fillText(a.name, 6 * dpr, y0 + laneH * 0.55);
    const run = (pred, y, h, style) => {
      g.fillStyle = style;
      let k = 0;
      while (k < n) {
        if (!pred(k)) { k++; continue; }
        let e = k;
        while (e < n && pred(e)) e++;
        g.fillRect(X(k / an.fps), y, Math.max(1, X(e / an.fps) - X(k / an.fps)), h);
        k = e;
      }
    };
    if (a.speech) run((k) => a.speech[k] >= 0.5, y0, laneH * 0.25, '#2e7d32');
    run((k) => a.state[k] === 1, y0 + laneH * 0.3, laneH * 0.2, '#ef6c00');
    run((k) => a.blink[k] > 0.5, y0 + laneH * 0.55, laneH * 0.1, '#90a4ae');
    // p_avert curve
    g.strokeStyle = '#ce93d8';
    g.lineWidth = dpr;
    g.beginPath();
    const step = Math.max(1, Math.floor(n / plotW));
    for (let k = 0; k < n; k += step) {
      const x = X(k / an.fps), y = y0 + laneH * 0.95 - laneH * 0.3 * a.p_avert[k];
      if (k === 0) g.moveTo(x, y); else g.lineTo(x, y);
    }
    g.stroke();
  });
  // time axis
  g.fillStyle = '#999';
  const yAxis = H - 4 * dpr;
  let tick = 1;
  for (const s of [0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300]) { tick = s; if (dur / s <= 16) break; }
  for (let t = 0; t <= dur + 1e-9; t += tick) {
    g.fillRect(X(t), 0, 1, H - 14 * dpr);
    g.fillText(t.toFixed(tick < 1 ? 1 : 0), X(t) + 2 * dpr, yAxis);
  }
  // cursor
  g.fillStyle = '#ffffff';
  g.fillRect(X(state.t) - dpr, 0, 2 * dpr, H);
  c._map = { left: left / dpr, plotW: plotW / dpr, dur };
}

function timelineSeek(ev) {
  const c = $('tl');
  if (!c._map) return;
  const r = c.getBoundingClientRect();
  const x = ev.clientX - r.left;
  const t = ((x - c._map.left) / c._map.plotW) * c._map.dur;
  seek(Math.max(0, Math.min(c._map.dur, t)));
  renderOnce();
}
let scrubbing = false;
$('tl').addEventListener('pointerdown', (e) => { scrubbing = true; $('tl').setPointerCapture(e.pointerId); timelineSeek(e); });
$('tl').addEventListener('pointermove', (e) => { if (scrubbing) timelineSeek(e); });
$('tl').addEventListener('pointerup', () => { scrubbing = false; });

// ---------------------------------------------------------------- playback
function play() {
  if (!state.anim || state.playing) return;
  if (state.t >= api.duration()) seek(0);
  state.playing = true;
  state.lastNow = performance.now();
  for (const a of state.audio) { a.playbackRate = state.speed; a.currentTime = state.t; a.play().catch(() => {}); }
  $('play').textContent = 'Pause';
}
function pause() {
  state.playing = false;
  for (const a of state.audio) a.pause();
  $('play').textContent = 'Play';
}
function tick(now) {
  if (state.playing) {
    // follow the audio clock when audio plays, else wall time
    const au = state.audio.find((a) => !a.paused && a.readyState >= 2);
    const t = au ? au.currentTime : state.t + ((now - state.lastNow) / 1000) * state.speed;
    state.lastNow = now;
    state.t = Math.min(api.duration(), t);
    applyPose();
    updateText();
    drawTimeline();
    if (state.t >= api.duration()) pause();
  }
  renderOnce();
  requestAnimationFrame(tick);
}

$('play').addEventListener('click', () => (state.playing ? pause() : play()));
$('speed').addEventListener('change', (e) => { state.speed = parseFloat(e.target.value); for (const a of state.audio) a.playbackRate = state.speed; });
$('rays').addEventListener('change', (e) => { state.rays = e.target.checked; if (state.anim) applyPose(); renderOnce(); });
window.addEventListener('keydown', (e) => {
  if (e.code === 'Space') { e.preventDefault(); state.playing ? pause() : play(); }
  if (state.anim && e.code === 'ArrowRight') seek(state.t + 1 / state.anim.fps);
  if (state.anim && e.code === 'ArrowLeft') seek(state.t - 1 / state.anim.fps);
});

async function readFileAsText(f) { return await f.text(); }
function loadAudioFile(f) {
  for (const a of state.audio) a.pause();
  const el = new Audio(URL.createObjectURL(f));
  state.audio = [el];
}
$('file-anim').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try { load(JSON.parse(await readFileAsText(f)), 'file'); } catch (err) { $('msg').textContent = 'Cannot load ' + f.name + ': ' + err.message; }
});
$('file-audio').addEventListener('change', (e) => { const f = e.target.files[0]; if (f) loadAudioFile(f); });
window.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('drag'); });
window.addEventListener('dragleave', () => document.body.classList.remove('drag'));
window.addEventListener('drop', async (e) => {
  e.preventDefault();
  document.body.classList.remove('drag');
  for (const f of e.dataTransfer.files) {
    if (f.type.startsWith('audio/')) loadAudioFile(f);
    else { try { load(JSON.parse(await readFileAsText(f)), 'file'); } catch (err) { $('msg').textContent = 'Cannot load ' + f.name + ': ' + err.message; } }
  }
});
window.addEventListener('resize', resize);
// the tool bar wraps (e.g. a longer title after loading): the stage changes size without a window resize
if (window.ResizeObserver) new ResizeObserver(() => resize()).observe(stage);

// ---------------------------------------------------------------- start
async function start() {
  resize();
  const embedded = document.getElementById('s3gaze-animation');
  const query = new URLSearchParams(location.search);
  const q = query.get('anim'), qa = query.get('audio');
  try {
    // ?anim=URL wins over the embedded animation; ?audio=URL over the animation's audio
    if (q) {
      if (location.protocol === 'file:') throw new Error('?anim= needs the page served over http (browsers block fetches from file://)');
      const r = await fetch(q);
      if (!r.ok) throw new Error(q + ': HTTP ' + r.status);
      load(await r.json(), 'query', qa);
    } else if (embedded) {
      load(JSON.parse(embedded.textContent), 'embedded', qa);
    }
  } catch (e) {
    api.error = e.message;
    $('msg').textContent = 'Cannot load the animation: ' + e.message;
    if (embedded && q) {
      try { load(JSON.parse(embedded.textContent), 'embedded', qa); } catch (e2) { /* reported below */ }
      api.error = e.message;
      $('msg').textContent = 'Cannot load ?anim=' + q + ': ' + e.message + ' (showing the embedded animation)';
    }
  }
  requestAnimationFrame(tick);
}
start();
