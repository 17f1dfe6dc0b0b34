#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tests/web/pack_test.sh: npm pack of bindings/npm (needs dist/ from bindings/wasm/build.sh),
# installed offline into an empty temporary folder (npm install ./s3gaze-X.tgz, with three and
# @pixiv/three-vrm from tests/web/node_modules), then under Node from that folder:
#   - the README's Browser example (the first ```js block of its "## Browser" section), driven
#     with two synthetic 48 kHz streams: the avatar's head must turn;
#   - tests/web/adapters_test.mjs (three.js nodes, TalkingHead/Ready Player Me, three-vrm).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
node=${NODE:-/usr/bin/node}
[ -f "$root/bindings/npm/dist/s3gaze_wasm.mjs" ] || { echo "pack_test: run bindings/wasm/build.sh first" >&2; exit 2; }
[ -d "$here/node_modules/three" ] || { echo "pack_test: run npm ci in tests/web first (scripts/deps.sh does)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$root/bindings/npm" && npm pack --silent --pack-destination "$work" >/dev/null)
tgz=$(ls "$work"/s3gaze-*.tgz)
echo "packed $(basename "$tgz") ($(stat -c %s "$tgz") bytes)"
tar -tzf "$tgz" | sort
mkdir "$work/app"
cd "$work/app"
printf '{ "name": "app", "private": true, "type": "module" }\n' > package.json
npm install --offline --no-audit --no-fund --loglevel=error "../$(basename "$tgz")" \
  "$here/node_modules/three" "$here/node_modules/@pixiv/three-vrm" >/dev/null
[ -f node_modules/s3gaze/dist/s3gaze_wasm.mjs ] || { echo "FAIL: the tarball did not install dist/s3gaze_wasm.mjs" >&2; exit 1; }
# The README example, then a driver.
awk '/^## Browser/{b=1} b&&/^```js/{c=1;next} c&&/^```/{exit} c' "$root/README.md" > readme_example.mjs
[ -s readme_example.mjs ] || { echo "FAIL: no js block in README.md's ## Browser section" >&2; exit 1; }
cat >> readme_example.mjs <<'JS'
// ---- driver (tests/web/pack_test.sh): 6 s; the avatar talks in bursts, the user is silent.
const mic = new Float32Array(480), tts = new Float32Array(480);
const rest = head.quaternion.clone();
let maxTurn = 0;
for (let b = 0; b < 600; ++b) {
  for (let i = 0; i < 480; ++i) tts[i] = (Math.floor(b / 120) % 2 ? 0 : 0.3) * Math.sin(2 * Math.PI * 180 * (b * 480 + i) / 48000);
  onAudio(mic, tts);
  maxTurn = Math.max(maxTurn, head.quaternion.angleTo(rest));
}
if (!(maxTurn > 0.001)) { console.error(`FAIL: README example: the head did not turn (${maxTurn})`); process.exit(1); }
console.log(`ok: README example: the avatar's head turned up to ${(maxTurn * 180 / Math.PI).toFixed(2)} deg`);
JS
"$node" readme_example.mjs
cp "$here/adapters_test.mjs" .
"$node" adapters_test.mjs
echo "pack_test: all checks passed"
