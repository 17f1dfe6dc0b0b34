// SPDX-License-Identifier: MIT
// Bundles the viewer (src/main.js + three.js) into ONE self-contained HTML page:
//   dist/viewer.html   the page (committed; the tool embeds it through its build)
// Usage: node build.mjs          build it
//        node build.mjs --check  build in memory and fail if the committed page differs
import { build } from 'esbuild';
import { readFile, writeFile, mkdir } from 'node:fs/promises';
import { createHash } from 'node:crypto';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const check = process.argv.includes('--check');
const threeVersion = JSON.parse(await readFile(path.join(here, 'node_modules/three/package.json'), 'utf8')).version;
const esbuildVersion = JSON.parse(await readFile(path.join(here, 'node_modules/esbuild/package.json'), 'utf8')).version;

const out = await build({
  entryPoints: [path.join(here, 'src/main.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['es2020'],
  charset: 'ascii',
  legalComments: 'eof',
  write: false,
  logLevel: 'warning',
});
let js = out.outputFiles[0].text;
js = js.replace(/<\/script/gi, '<\\/script').replace(/<!--/g, '<\\!--');
const template = await readFile(path.join(here, 'src/index.html'), 'utf8');
if (!template.includes('/*S3GAZE_VIEWER_JS*/') || !template.includes('<!--S3GAZE_ANIMATION-->'))
  throw new Error('src/index.html lacks the placeholders');
const page = template.replace('/*S3GAZE_VIEWER_JS*/', () => js);
if (/[^\x00-\x7f]/.test(page)) throw new Error('page has non-ASCII characters');
if (page.includes(')s3v"')) throw new Error('page contains the raw-string delimiter');

const sha = createHash('sha256').update(page).digest('hex');
// The page is committed as viewer/dist/viewer.html; programs embed it through their build
// (cmake/viewer_page.cmake), so no header of the library carries it and no node is needed
// to build.
const distPath = path.join(here, 'dist', 'viewer.html');
if (check) {
  const old = await readFile(distPath, 'utf8').catch(() => '');
  if (old !== page) {
    console.error(`${distPath} is out of date: run "node viewer/build.mjs"`);
    process.exit(1);
  }
  console.log(`viewer page up to date (${page.length} bytes, sha256 ${sha})`);
} else {
  await mkdir(path.join(here, 'dist'), { recursive: true });
  await writeFile(distPath, page);
  console.log(`wrote dist/viewer.html (${page.length} bytes, sha256 ${sha})`);
}
