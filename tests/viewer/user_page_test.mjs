// SPDX-License-Identifier: MIT
// Headless-browser test of a page written by `s3gaze animate SCENE -o OUT.html` for a
// user-made scene (tests/viewer/three_agents: three agents, a mix + RTTM, a static and a moving
// hotspot), and of what may replace the embedded animation.
//
//   node tests/viewer/user_page_test.mjs DIR [--shot OUT.png]
//
// DIR holds three.html (the page), three.json (the same animation as a file), two.json (another
// animation, the demo's) and two.wav (audio for it). Checks, in Debian's Chromium through
// playwright-core:
//  - from file://: the page shows its embedded animation (3 agents, frame count), the embedded
//    audio (a data: URI of the right duration), each hotspot with its name label, the moving
//    one with its path through every frame; every agent and every hotspot position is in view;
//    dragging the mouse orbits the camera and the wheel zooms; the file picker replaces the
//    embedded animation;
//  - over http (a server on 127.0.0.1 started here): three.html?anim=two.json&audio=two.wav
//    shows two.json with two.wav instead of the embedded animation;
//  - file:// with ?anim= explains that browsers block such fetches and keeps the embedded one.
// Saves a screenshot. Exit 0 when every check passes; prints "N passed, N failed".
import { createRequire } from 'node:module';
import { readFile, mkdtemp, rm } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', '..', 'viewer', 'package.json'));
const { chromium } = require('playwright-core');

const args = process.argv.slice(2);
const dir = path.resolve(args[0] || '.');
const si = args.indexOf('--shot');
const shot = si >= 0 ? path.resolve(args[si + 1]) : path.join(dir, 'user_page.png');
const three = JSON.parse(await readFile(path.join(dir, 'three.json'), 'utf8'));
const two = JSON.parse(await readFile(path.join(dir, 'two.json'), 'utf8'));
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
if (!existsSync(executablePath)) {
  console.error(`no Chromium at ${executablePath}`);
  process.exit(2);
}
let passed = 0, failed = 0;
const check = (ok, what) => {
  if (ok) passed++;
  else { failed++; console.log('FAIL: ' + what); }
};

// A static file server on 127.0.0.1 for DIR (the query-string override needs http).
const types = { '.html': 'text/html', '.json': 'application/json', '.wav': 'audio/wav' };
const server = http.createServer(async (req, res) => {
  const rel = decodeURIComponent(new URL(req.url, 'http://x').pathname).replace(/^\/+/, '');
  const f = path.join(dir, rel);
  if (!f.startsWith(dir) || !existsSync(f)) { res.writeHead(404); res.end(); return; }
  const body = await readFile(f);
  res.writeHead(200, { 'Content-Type': types[path.extname(f)] || 'application/octet-stream', 'Content-Length': body.length });
  res.end(body);
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
const base = `http://127.0.0.1:${server.address().port}/`;

const userDataDir = await mkdtemp(path.join(os.tmpdir(), 's3gaze-viewer-chromium-'));
const browser = await chromium.launchPersistentContext(userDataDir, {
  executablePath, headless: true, viewport: { width: 1280, height: 760 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const errors = [];
async function open(url) {
  const page = await browser.newPage();
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  // nothing but this machine: file:, data:, blob: and the local server
  await page.route('**/*', (route) => {
    const u = route.request().url();
    if (u.startsWith('file:') || u.startsWith('data:') || u.startsWith('blob:') || u.startsWith(base)) return route.continue();
    errors.push('external request ' + u);
    return route.abort();
  });
  await page.goto(url);
  await page.waitForFunction(() => window.s3gaze && (window.s3gaze.ready || window.s3gaze.error), null, { timeout: 30000 });
  return page;
}
const names = (a) => JSON.stringify(a.agents.map((x) => x.name));
const fileUrl = pathToFileURL(path.join(dir, 'three.html')).href;
try {
  // ---- the page as written, from file://
  const page = await open(fileUrl);
  const st = await page.evaluate(() => ({ error: s3gaze.error, source: s3gaze.source(), agents: s3gaze.agents(),
                                          frames: s3gaze.anim.frame_count, hot: s3gaze.hotspotNames() }));
  check(!st.error && st.source === 'embedded', `embedded animation shown (source ${st.source}, error ${st.error})`);
  check(JSON.stringify(st.agents) === names(three) && st.agents.length === 3, `three agents ${st.agents}`);
  check(st.frames === three.frame_count, `frame count ${st.frames}`);
  check(JSON.stringify(st.hot) === JSON.stringify(three.hotspots.map((h) => h.name)), `hotspots ${st.hot}`);
  const moving = three.hotspots.findIndex((h) => h.positions.length > 1);
  check(moving >= 0, 'the scene has a moving hotspot');
  const pathPts = await page.evaluate((i) => s3gaze.hotspotPathPoints(i), moving);
  check(pathPts === three.frame_count, `moving hotspot drawn with its path (${pathPts} points)`);
  const labels = await page.evaluate(() => [...document.querySelectorAll('.label.hotspot')].map((e) => e.textContent));
  check(JSON.stringify(labels) === JSON.stringify(three.hotspots.map((h) => h.name)), `hotspot name labels ${labels}`);
  // the camera frames agents and hotspots (every position of the moving one)
  const pts = three.agents.map((a) => a.position);
  for (const h of three.hotspots) for (const p of h.positions) pts.push(p);
  const out = [];
  for (const p of pts) if (!(await page.evaluate((p) => s3gaze.inView(p), p))) out.push(p);
  check(out.length === 0, `every agent and hotspot position in view (${out.length} of ${pts.length} outside: ${JSON.stringify(out.slice(0, 3))})`);
  // embedded audio: a data: URI, as long as the animation
  await page.waitForFunction(() => s3gaze.audioTracks().every((a) => a.readyState >= 1 || a.error), null, { timeout: 15000 }).catch(() => {});
  const tracks = await page.evaluate(() => s3gaze.audioTracks());
  const dur = three.frame_count / three.fps;
  check(tracks.length === 1 && tracks[0].src.startsWith('data:audio/wav;base64,'), `audio embedded (${tracks.map((t) => t.src.slice(0, 30))})`);
  check(tracks.length === 1 && tracks[0].error === 0 && Math.abs(tracks[0].duration - dur) < 0.05, `embedded audio plays: ${tracks[0] && tracks[0].duration} s`);
  // screenshot at a moment when an agent looks away, if any
  let k = three.agents[0].state.findIndex((s) => s === 1);
  if (k < 0) k = Math.floor(three.frame_count / 2);
  await page.evaluate((t) => s3gaze.seek(t), (k + 2) / three.fps);
  await page.waitForTimeout(300);
  await page.screenshot({ path: shot });
  console.log(`screenshot: ${shot}`);
  // the mouse orbits (drag) and zooms (wheel)
  const box = await page.locator('#stage canvas').boundingBox();
  const cam0 = await page.evaluate(() => s3gaze.camera());
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 160, box.y + box.height / 2 + 20, { steps: 8 });
  await page.mouse.up();
  const cam1 = await page.evaluate(() => s3gaze.camera());
  const dist = (c) => Math.hypot(...c.position.map((v, i) => v - c.target[i]));
  const moved = Math.hypot(...cam1.position.map((v, i) => v - cam0.position[i]));
  check(moved > 0.1 && Math.abs(dist(cam1) - dist(cam0)) < 0.05 * dist(cam0), `drag orbits: camera moved ${moved.toFixed(3)} m at distance ${dist(cam0).toFixed(2)} -> ${dist(cam1).toFixed(2)}`);
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -600);
  await page.waitForTimeout(300);
  const cam2 = await page.evaluate(() => s3gaze.camera());
  check(dist(cam2) < 0.9 * dist(cam1), `wheel zooms in: distance ${dist(cam1).toFixed(2)} -> ${dist(cam2).toFixed(2)}`);
  // the file picker replaces the embedded animation
  await page.setInputFiles('#file-anim', path.join(dir, 'two.json'));
  await page.waitForFunction(() => s3gaze.source() === 'file', null, { timeout: 20000 }).catch(() => {});
  const fp = await page.evaluate(() => ({ source: s3gaze.source(), agents: s3gaze.agents() }));
  check(fp.source === 'file' && JSON.stringify(fp.agents) === names(two), `file picker replaces the embedded animation (${fp.source}: ${fp.agents})`);
  await page.close();

  // ---- over http: ?anim=URL&audio=URL override the embedded animation and its audio
  const q = await open(base + 'three.html?anim=two.json&audio=two.wav');
  const qs = await q.evaluate(() => ({ error: s3gaze.error, source: s3gaze.source(), agents: s3gaze.agents(), frames: s3gaze.anim.frame_count }));
  check(!qs.error && qs.source === 'query', `query string wins over the embedded animation (source ${qs.source}, error ${qs.error})`);
  check(JSON.stringify(qs.agents) === names(two) && qs.frames === two.frame_count, `query animation shown: ${qs.agents}, ${qs.frames} frames`);
  const kk = Math.floor(two.frame_count / 2);
  const shown = await q.evaluate((t) => { s3gaze.seek(t); return s3gaze.shownHead(0); }, kk / two.fps);
  check(Math.abs(shown.yaw - two.agents[0].head[kk][1]) < 1e-3, `query animation's head at frame ${kk}`);
  await q.waitForFunction(() => s3gaze.audioTracks().every((a) => a.readyState >= 1 || a.error), null, { timeout: 15000 }).catch(() => {});
  const qa = await q.evaluate(() => s3gaze.audioTracks());
  check(qa.length === 1 && qa[0].src === base + 'two.wav' && qa[0].error === 0 && qa[0].duration > 1, `?audio= replaces the audio (${qa.map((t) => t.src + ' ' + t.duration)})`);
  await q.close();

  // ---- file:// with ?anim=: says why, keeps the embedded animation
  const f = await open(fileUrl + '?anim=two.json');
  const fs2 = await f.evaluate(() => ({ error: s3gaze.error, source: s3gaze.source(), msg: document.getElementById('msg').textContent }));
  check(fs2.source === 'embedded' && /file:\/\//.test(fs2.msg), `file:// + ?anim explains (${fs2.msg}) and shows the embedded one (${fs2.source})`);
  await f.close();
  check(errors.length === 0, `no page errors (${errors.join(' | ')})`);
} finally {
  await browser.close();
  server.close();
  await rm(userDataDir, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
