# SPDX-License-Identifier: MIT
"""Loads the s3gaze C API shared library (libs3gaze.so / s3gaze.dll / libs3gaze.dylib) with ctypes.

Where it looks, in order:
  1. the file named by the environment variable S3GAZE_LIBRARY;
  2. next to this module (``pip install ./bindings/python`` copies the library here), or next to
     the package folder (e.g. both copied into Blender's add-on folder);
  3. the build trees of the source checkout this module lives in (``<repo>/build/*/lib``,
     the most recently built first), so ``PYTHONPATH=bindings/python`` works from a build tree.
"""
import ctypes
import glob
import os
import sys

if sys.platform.startswith("win"):
    LIBRARY_NAME = "s3gaze.dll"
elif sys.platform == "darwin":
    LIBRARY_NAME = "libs3gaze.dylib"
else:
    LIBRARY_NAME = "libs3gaze.so"

ABI_VERSION = 1


def candidates():
    env = os.environ.get("S3GAZE_LIBRARY")
    if env:
        yield env
        return
    here = os.path.dirname(os.path.abspath(__file__))
    yield os.path.join(here, LIBRARY_NAME)
    yield os.path.join(os.path.dirname(here), LIBRARY_NAME)
    repo = os.path.dirname(os.path.dirname(os.path.dirname(here)))  # bindings/python/s3gaze -> repo
    found = glob.glob(os.path.join(repo, "build", "*", "lib", LIBRARY_NAME))
    found.sort(key=lambda p: os.path.getmtime(p), reverse=True)
    for p in found:
        yield p


def load():
    tried = []
    for path in candidates():
        tried.append(path)
        if os.path.isfile(path):
            lib = ctypes.CDLL(os.path.abspath(path))
            lib.s3gaze_abi_version.restype = ctypes.c_uint32
            abi = lib.s3gaze_abi_version()
            if abi != ABI_VERSION:
                raise ImportError("s3gaze: %s has ABI version %d, this module needs %d" % (path, abi, ABI_VERSION))
            return lib, path
    raise ImportError(
        "s3gaze: cannot find the C API library %s (looked at: %s). Build it "
        "(cmake --build build/release --target s3gaze_capi) or set S3GAZE_LIBRARY to its path."
        % (LIBRARY_NAME, ", ".join(tried) or "nothing"))
