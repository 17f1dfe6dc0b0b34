#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""README.md's Quick start as a user types it: runs the block's `bash scripts/setup.sh` line
(with --no-deps --build-dir BUILD, setup.sh's documented options for a machine whose packages
and build are already there) in an empty directory, and checks that every file the paragraph
after the block says the demo writes into ./s3gaze-demo/ is there and not empty, and that the
demo writes nothing the paragraph does not name.

    /usr/bin/python3 tests/readme/check_quick_start.py REPO_ROOT BUILD_DIR WORK_DIR

Exit 1 with one line per problem, 0 when the README and setup.sh agree.
"""
import json
import os
import re
import shlex
import shutil
import subprocess
import sys

root, build, work = (os.path.abspath(p) for p in sys.argv[1:4])
readme = open(os.path.join(root, "README.md"), encoding="utf-8").read()
problems = []

m = re.search(r"^## Quick start[^\n]*\n(.*?)(?=^## )", readme, re.S | re.M)
if not m:
    sys.exit("README.md: no '## Quick start' section")
section = m.group(1)
block = re.search(r"```sh\n(.*?)```", section, re.S)
if not block:
    sys.exit("README.md, Quick start: no ```sh block")
setup = [l for l in block.group(1).splitlines() if "scripts/setup.sh" in l]
if len(setup) != 1:
    sys.exit("README.md, Quick start: expected one line running scripts/setup.sh, found %d" % len(setup))
argv = shlex.split(setup[0], comments=True)
if argv[:2] != ["bash", "scripts/setup.sh"]:
    sys.exit("README.md, Quick start: '%s' is not `bash scripts/setup.sh ...`" % setup[0])

# The paragraph that lists the demo's files: every `name` with a dot in it is a file, except
# the data folder it names; `<agent>` stands for each agent of the demo scene.
para = re.search(r"`scripts/setup.sh` writes(.*?)\n\n", section, re.S)
if not para:
    sys.exit("README.md, Quick start: no paragraph starting '`scripts/setup.sh` writes'")
text = para.group(1)
out_m = re.search(r"into `\./([^`/]+)/`", text)
if not out_m:
    sys.exit("README.md, Quick start: the paragraph names no output folder (into `./DIR/`)")
out_name = out_m.group(1)
scene = json.load(open(os.path.join(root, "examples", "data", "demo", "scene.json")))
agents = [a["name"] for a in scene["agents"]]
expected = set()
for name in re.findall(r"`([^`]+)`", text):
    if "/" in name or "." not in name:
        continue
    for a in agents if "<agent>" in name else [None]:
        expected.add(name.replace("<agent>", a) if a else name)
if "the WAVs" in text:
    expected |= {os.path.basename(a["audio"]) for a in scene["agents"]}
if len(expected) < 5:
    sys.exit("README.md, Quick start: found only %s as the demo's files" % sorted(expected))

# Run it from the repository as the README does, the output landing in the current directory.
cwd = os.path.join(work, "user")
shutil.rmtree(cwd, ignore_errors=True)
os.makedirs(cwd)
cmd = ["bash", os.path.join(root, "scripts", "setup.sh")] + argv[2:] + ["--no-deps", "--build-dir", build]
print("running:", " ".join(shlex.quote(c) for c in cmd), "in", cwd, flush=True)
r = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
print(r.stdout[-3000:])
if r.returncode != 0:
    sys.exit("setup.sh exited %d" % r.returncode)
out = os.path.join(cwd, out_name)
if not os.path.isdir(out):
    sys.exit("setup.sh wrote no ./%s/ (README: `./%s/`)" % (out_name, out_name))
for f in sorted(expected):
    p = os.path.join(out, f)
    if not os.path.isfile(p):
        problems.append("README.md lists %s, setup.sh did not write it" % f)
    elif os.path.getsize(p) == 0:
        problems.append("%s is empty" % p)
for f in sorted(os.listdir(out)):
    if f not in expected:
        problems.append("setup.sh wrote %s, which README.md's Quick start does not list" % f)
for p in problems:
    print("FAIL:", p)
if not problems:
    print("%d files, as README.md lists them: %s" % (len(expected), " ".join(sorted(expected))))
shutil.rmtree(cwd, ignore_errors=True)
sys.exit(1 if problems else 0)
