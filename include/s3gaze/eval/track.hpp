// SPDX-License-Identifier: MIT
// eval/track.hpp: the per-frame tracker stream and label track that the data-preparation and
// evaluation tools (eval/annotate, eval/rhythm, eval/metrics) work on.
//
// Angles are radians in the project's conventions (docs/conventions.md): yaw positive toward
// the filmed person's left, pitch positive downward, roll positive tilting the top of the
// head toward the person's right. The gaze is the eye-in-world direction (head and eyes
// together) in the camera's frame with the person at rest facing the camera; the head
// rotation is R = Ry(yaw)·Rx(pitch)·Rz(roll) in the same frame. The readers in
// io/tracker_csv.hpp convert OpenFace's camera-frame angles to these.
//
// These tools run offline over whole recordings: they use std::vector (set-up style code,
// not a hot path) but never throw and never use <random>.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../core/interval.hpp"

namespace s3gaze::eval {

/// One tracker frame.
struct track_frame {
  double time_s = 0.0;
  double gaze_yaw = 0.0;    ///< radians, + toward the person's left
  double gaze_pitch = 0.0;  ///< radians, + downward
  double head_pitch = 0.0;  ///< radians, + downward (chin down)
  double head_yaw = 0.0;    ///< radians, + toward the person's left
  double head_roll = 0.0;   ///< radians, + top of the head toward the person's right
  double confidence = 1.0;  ///< tracker confidence in [0, 1]
  bool tracked = true;      ///< false when the tracker reports failure (OpenFace success = 0)
};

/// A whole tracker stream, frames in non-decreasing time.
struct track {
  std::vector<track_frame> frames;
  bool has_head = true;  ///< false when the input had no head-pose columns
};

/// Per-frame gaze state of a label track.
enum label_state : std::int8_t { k_unknown = -1, k_focus = 0, k_averted = 1 };

/// Labels at (possibly irregular) times. state[i] is one of label_state.
struct label_track {
  std::vector<double> time_s;
  std::vector<std::int8_t> state;
  std::size_t size() const noexcept { return state.size(); }
};

/// A focus interval [start_s, end_s) (core/interval.hpp).
using interval = s3gaze::interval;

}  // namespace s3gaze::eval
