// SPDX-License-Identifier: MIT
// s3gaze: speech, script and scene driven head and eye animation.
// version.hpp: the library version, as macros and as constexpr values.
//
// The one place the version is written (semantic versioning, https://semver.org; the changes
// of each release are in CHANGELOG.md): the three numbers below. CMakeLists.txt reads them
// for project(VERSION) and the installed package's version file, `s3gaze --version` prints
// S3GAZE_VERSION_STRING, and the test "docs: one version everywhere" checks that all of them
// and CHANGELOG.md's newest release agree.
#pragma once

#define S3GAZE_VERSION_MAJOR 0
#define S3GAZE_VERSION_MINOR 1
#define S3GAZE_VERSION_PATCH 0

#define S3GAZE_VERSION_DETAIL_STR2(x) #x
#define S3GAZE_VERSION_DETAIL_STR(x) S3GAZE_VERSION_DETAIL_STR2(x)
#define S3GAZE_VERSION_STRING                     \
  S3GAZE_VERSION_DETAIL_STR(S3GAZE_VERSION_MAJOR) "." \
  S3GAZE_VERSION_DETAIL_STR(S3GAZE_VERSION_MINOR) "." \
  S3GAZE_VERSION_DETAIL_STR(S3GAZE_VERSION_PATCH)
#define S3GAZE_VERSION_NUMBER \
  (S3GAZE_VERSION_MAJOR * 10000 + S3GAZE_VERSION_MINOR * 100 + S3GAZE_VERSION_PATCH)

namespace s3gaze {
struct version_info {
  int major, minor, patch;
  const char* string;
};
inline constexpr version_info k_version{S3GAZE_VERSION_MAJOR, S3GAZE_VERSION_MINOR,
                                        S3GAZE_VERSION_PATCH, S3GAZE_VERSION_STRING};
}  // namespace s3gaze
