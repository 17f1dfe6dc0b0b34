// SPDX-License-Identifier: MIT
// Headless-browser test of the s3gaze viewer page.
//
//   node tests/viewer/viewer_test.mjs DIR [--page viewer.html] [--anim ANIM.json] [--shot OUT.png]
//
// Opens DIR/viewer.html (the page the tool writes, with the animation embedded) in Debian's
// Chromium through playwright-core, checks that it loaded the animation, seeks to several
// times, reads the head (and eye) rotation the page SHOWS (decomposed from the three.js scene
// graph by window.s3gaze.shownHead) and compares it with the animation JSON read here from
// disk (DIR/<anim>, default: the only *.json in DIR), interpolated the way the documented
// playback is (linear between frames). Clicks the timeline to check seeking by mouse, and
// saves a screenshot. Exit code 0 when every check passes; prints "N passed, N failed".
//
// Modules come from viewer/node_modules (cd viewer && npm ci). Chromium: /usr/bin/chromium
// or $CHROMIUM.
import { createRequire } from 'node:module';
import { readFile, readdir, mkdtemp, rm } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', '..', 'viewer', 'package.json'));
const { chromium } = require('playwright-core');

const args = process.argv.slice(2);
const opt = (name, def) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : def;
};
const dir = args.find((a, i) => !a.startsWith('--') && (i === 0 || !args[i - 1].startsWith('--')));
if (!dir) {
  console.error('usage: node viewer_test.mjs DIR [--page viewer.html] [--anim ANIM.json] [--shot OUT.png]');
  process.exit(2);
}
const pagePath = path.resolve(dir, opt('--page', 'viewer.html'));
let animName = opt('--anim', null);
if (!animName) {
  const jsons = (await readdir(dir)).filter((f) => f.endsWith('.json'));
  if (jsons.length !== 1) {
    console.error(`${dir}: give --anim (found ${jsons.length} .json files)`);
    process.exit(2);
  }
  animName = jsons[0];
}
const shot = path.resolve(opt('--shot', path.join(dir, 'viewer_screenshot.png')));
const anim = JSON.parse(await readFile(path.resolve(dir, animName), 'utf8'));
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

// The file's head angles at time t, interpolated as the viewer documents.
function expectedHead(a, t) {
  const n = anim.frame_count;
  const x = Math.max(0, Math.min(n - 1, t * anim.fps));
  const k = Math.min(n - 1, Math.floor(x + 1e-6));
  const k1 = Math.min(n - 1, k + 1);
  const u = k1 === k ? 0 : Math.max(0, x - k);
  const h = a.head[k].map((v, i) => v + (a.head[k1][i] - v) * u);
  return { pitch: h[0], yaw: h[1], roll: h[2], k };
}

const userDataDir = await mkdtemp(path.join(os.tmpdir(), 's3gaze-viewer-chromium-'));
// A fresh profile (--user-data-dir) per run: playwright takes it as launchPersistentContext's
// first argument.
const browser = await chromium.launchPersistentContext(userDataDir, {
  executablePath,
  headless: true,
  viewport: { width: 1280, height: 760 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         // software WebGL (SwiftShader) so the 3D view renders without a GPU
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = browser.pages()[0] || await browser.newPage();
  const consoleErrors = [];
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  // No network: any request other than file:// or data:/blob: is a bug in the page.
  const external = [];
  await page.route('**/*', (route) => {
    const u = route.request().url();
    if (u.startsWith('file:') || u.startsWith('data:') || u.startsWith('blob:')) return route.continue();
    external.push(u);
    return route.abort();
  });
  await page.goto(pathToFileURL(pagePath).href);
  await page.waitForFunction(() => window.s3gaze && (window.s3gaze.ready || window.s3gaze.error), null, { timeout: 20000 });
  const st = await page.evaluate(() => ({ ready: s3gaze.ready, error: s3gaze.error, webgl: s3gaze.webgl,
                                          agents: s3gaze.agents(), duration: s3gaze.duration() }));
  check(st.ready && !st.error, `page loaded the animation (error: ${st.error})`);
  check(JSON.stringify(st.agents) === JSON.stringify(anim.agents.map((a) => a.name)), `agents ${st.agents}`);
  check(Math.abs(st.duration - anim.frame_count / anim.fps) < 1e-9, `duration ${st.duration}`);
  console.log(`page: ${st.agents.length} agents, ${st.duration.toFixed(2)} s, WebGL ${st.webgl ? 'on' : 'OFF'}`);
  check(st.webgl, 'WebGL renderer created');

  // Seek to frame times and to times between frames; compare the shown rotation.
  // Tolerance 1e-3 deg: the scene stores float32 quaternions (about 1e-5 deg of error at
  // these angles) and the decomposition back to Euler angles adds rounding of that order.
  const dur = anim.frame_count / anim.fps;
  const times = [0, 1 / anim.fps, 0.25 * dur, (Math.floor(0.5 * dur * anim.fps) + 0.5) / anim.fps, 0.77 * dur,
                 (anim.frame_count - 1) / anim.fps];
  let worst = 0;
  for (const t of times) {
    for (let i = 0; i < anim.agents.length; i++) {
      const shown = await page.evaluate(([t, i]) => { s3gaze.seek(t); return s3gaze.shownHead(i); }, [t, i]);
      const want = expectedHead(anim.agents[i], t);
      const err = Math.max(Math.abs(shown.pitch - want.pitch), Math.abs(shown.yaw - want.yaw), Math.abs(shown.roll - want.roll));
      worst = Math.max(worst, err);
      check(err < 1e-3, `t=${t.toFixed(4)} agent ${i}: shown ${JSON.stringify(shown)} vs file ${JSON.stringify(want)}`);
    }
  }
  console.log(`head rotation: ${times.length * anim.agents.length} comparisons, worst |shown - file| = ${worst.toExponential(2)} deg`);
  // The comparison can fail: a head that is not at rest somewhere must differ from zero.
  const moving = anim.agents.some((a) => a.head.some((h) => Math.abs(h[1]) > 1));
  if (moving) {
    const k = anim.agents[0].head.findIndex((h) => Math.abs(h[1]) > 1);
    const shown = await page.evaluate((t) => { s3gaze.seek(t); return s3gaze.shownHead(0); }, k / anim.fps);
    check(Math.abs(shown.yaw) > 1 && Math.abs(shown.yaw - anim.agents[0].head[k][1]) < 1e-3, 'a turned head is shown turned');
  }
  // Eyes too, at a frame time.
  {
    const k = Math.floor(anim.frame_count / 3);
    const eyes = await page.evaluate((t) => { s3gaze.seek(t); return s3gaze.shownEyes(0); }, k / anim.fps);
    const a = anim.agents[0];
    check(Math.abs(eyes.left.pitch - a.eye_left[k][0]) < 1e-3 && Math.abs(eyes.left.yaw - a.eye_left[k][1]) < 1e-3,
          `left eye at frame ${k}: ${JSON.stringify(eyes.left)} vs ${a.eye_left[k]}`);
    check(Math.abs(eyes.right.pitch - a.eye_right[k][0]) < 1e-3 && Math.abs(eyes.right.yaw - a.eye_right[k][1]) < 1e-3,
          `right eye at frame ${k}`);
    // Upper lids: turned down by the file's lid closure x 50 deg (docs/output-formats.md,
    // "Eyelids"); at a frame where a lid is away from level, so a viewer ignoring it fails.
    const kl = a.lid ? Math.max(0, a.lid.findIndex((l) => Math.abs(l[0]) > 0.1)) : -1;
    check(kl >= 0, 'the file has lids away from level');
    if (kl >= 0) {
      const lids = await page.evaluate((t) => { s3gaze.seek(t); return s3gaze.shownLids(0); }, kl / anim.fps);
      const want = a.lid[kl].map((l) => Math.max(-0.56, Math.min(1, l)) * 50);
      check(Math.abs(lids[0] - want[0]) < 1e-3 && Math.abs(lids[1] - want[1]) < 1e-3 && Math.abs(want[0]) > 5,
            `lids at frame ${kl}: shown ${lids} deg vs file ${want}`);
    }
  }
  // Seeking with the mouse: click the timeline at 60 % of its plotted width.
  {
    const box = await page.locator('#tl').boundingBox();
    const map = await page.evaluate(() => document.getElementById('tl')._map);
    const x = box.x + map.left + 0.6 * map.plotW;
    await page.mouse.click(x, box.y + box.height / 2);
    const t = await page.evaluate(() => s3gaze.time());
    check(Math.abs(t - 0.6 * dur) < 2 * dur / map.plotW + 1e-6, `timeline click seeks to 60 %: t=${t}`);
    const txt = await page.locator('#time').textContent();
    check(txt.startsWith(t.toFixed(2)), `time display "${txt}"`);
  }
  // Play for a moment: time advances.
  {
    const t0 = await page.evaluate(() => { s3gaze.seek(0); s3gaze.play(); return s3gaze.time(); });
    await page.waitForTimeout(400);
    const t1 = await page.evaluate(() => { const t = s3gaze.time(); s3gaze.pause(); return t; });
    check(t1 > t0 + 0.1, `playback advances time (${t0} -> ${t1})`);
  }
  // Screenshot at a moment with gaze aversion when there is one.
  {
    let k = anim.agents[0].state.findIndex((s) => s === 1);
    if (k < 0) k = Math.floor(anim.frame_count / 2);
    await page.evaluate((t) => s3gaze.seek(t), (k + 2) / anim.fps);
    await page.waitForTimeout(200);
    await page.screenshot({ path: shot });
    console.log(`screenshot: ${shot}`);
    // the 3D view is not blank: the canvas has more than one colour
    const distinct = await page.evaluate(() => {
      const c = document.querySelector('#stage canvas');
      if (!c) return 0;
      const g = document.createElement('canvas');
      g.width = 64; g.height = 40;
      const x = g.getContext('2d');
      x.drawImage(c, 0, 0, 64, 40);
      const d = x.getImageData(0, 0, 64, 40).data;
      const s = new Set();
      for (let i = 0; i < d.length; i += 4) s.add((d[i] >> 4) * 256 + (d[i + 1] >> 4) * 16 + (d[i + 2] >> 4));
      return s.size;
    });
    check(distinct > 8, `3D view rendered something (${distinct} distinct colours)`);
  }
  // Audio named in the animation loads from beside the page.
  if (anim.audio || anim.agents.some((a) => a.audio)) {
    await page.waitForFunction(() => s3gaze.audioTracks().every((a) => a.readyState >= 1 || a.error), null, { timeout: 10000 })
      .catch(() => {});
    const tracks = await page.evaluate(() => s3gaze.audioTracks());
    check(tracks.length >= 1, 'audio track created');
    for (const tr of tracks)
      check(tr.error === 0 && Math.abs(tr.duration - dur) < 0.05, `audio ${tr.src}: duration ${tr.duration} s, error ${tr.error}`);
  }
  // The page without an embedded animation loads one through its file input.
  const emptyPage = path.join(path.dirname(pagePath), 'viewer_empty.html');
  if (existsSync(emptyPage)) {
    const p2 = await browser.newPage();
    p2.on('pageerror', (e) => consoleErrors.push(String(e)));
    await p2.goto(pathToFileURL(emptyPage).href);
    await p2.waitForFunction(() => window.s3gaze !== undefined, null, { timeout: 20000 });
    check(!(await p2.evaluate(() => s3gaze.ready)), 'empty page starts without an animation');
    await p2.setInputFiles('#file-anim', path.resolve(dir, animName));
    await p2.waitForFunction(() => s3gaze.ready, null, { timeout: 20000 });
    const k = Math.floor(anim.frame_count / 2);
    const shown = await p2.evaluate((t) => { s3gaze.seek(t); return s3gaze.shownHead(0); }, k / anim.fps);
    check(Math.abs(shown.yaw - anim.agents[0].head[k][1]) < 1e-3, `file input: loaded and shows frame ${k}`);
    await p2.close();
  }
  check(external.length === 0, `no network requests (${external.join(', ')})`);
  check(consoleErrors.length === 0, `no page errors (${consoleErrors.join(' | ')})`);
} finally {
  await browser.close();
  await rm(userDataDir, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
