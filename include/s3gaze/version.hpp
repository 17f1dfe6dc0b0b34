// s3gaze: speech, script and scene driven head and eye animation.
// version.hpp: the library version, as macros and as constexpr values.
#pragma once

#define S3GAZE_VERSION_MAJOR 0
#define S3GAZE_VERSION_MINOR 1
#define S3GAZE_VERSION_PATCH 0
#define S3GAZE_VERSION_STRING "0.1.0"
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
