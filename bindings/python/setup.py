# SPDX-License-Identifier: MIT
"""Packs the s3gaze C API shared library into the Python package.

`pip install ./bindings/python` (offline: add --no-build-isolation) copies the library into the
package, from, in order:
  1. the file named by S3GAZE_LIBRARY;
  2. the most recently built <repo>/build/*/lib/libs3gaze.so (s3gaze.dll, libs3gaze.dylib);
  3. otherwise it builds it: cmake configures the repository into <repo>/build/python-capi
     (Release, only the C API) and builds the target s3gaze_capi (needs cmake, a C++17 compiler
     and the library's dependencies: scripts/deps.sh).
"""
import glob
import os
import shutil
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
if sys.platform.startswith("win"):
    NAME = "s3gaze.dll"
elif sys.platform == "darwin":
    NAME = "libs3gaze.dylib"
else:
    NAME = "libs3gaze.so"


def find_or_build():
    env = os.environ.get("S3GAZE_LIBRARY")
    if env:
        if not os.path.isfile(env):
            sys.exit("S3GAZE_LIBRARY=%s: no such file" % env)
        return env
    found = sorted(glob.glob(os.path.join(REPO, "build", "*", "lib", NAME)), key=os.path.getmtime, reverse=True)
    if found:
        return found[0]
    if not os.path.isfile(os.path.join(REPO, "bindings", "c", "src", "s3gaze_capi.cpp")):
        sys.exit("cannot find %s: set S3GAZE_LIBRARY to the built library" % NAME)
    bdir = os.path.join(REPO, "build", "python-capi")
    print("building %s in %s" % (NAME, bdir))
    subprocess.check_call(["cmake", "-S", REPO, "-B", bdir, "-DCMAKE_BUILD_TYPE=Release", "-DS3GAZE_BUILD_TESTS=OFF",
                           "-DS3GAZE_BUILD_EXAMPLES=OFF", "-DS3GAZE_BUILD_HEADER_CHECK=OFF", "-DS3GAZE_BUILD_BINDINGS=ON"])
    subprocess.check_call(["cmake", "--build", bdir, "--target", "s3gaze_capi"])
    return os.path.join(bdir, "lib", NAME)


class build_with_library(build_py):
    def run(self):
        super().run()
        lib = find_or_build()
        dst = os.path.join(self.build_lib, "s3gaze", NAME)
        print("packing %s" % lib)
        shutil.copyfile(lib, dst)


setup(cmdclass={"build_py": build_with_library})
