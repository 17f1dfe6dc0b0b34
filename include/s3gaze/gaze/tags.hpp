// SPDX-License-Identifier: MIT
// gaze/tags.hpp: timed script tags (the animator's overrides), as the planner and the
// motion layer consume them.
//
// The tagged-script text and its alignment to the audio live in io/script.hpp; what comes
// out of there is a list of tag_span values: a kind, the agent it belongs to (the speaker of
// the line), a time interval [start_s, end_s) and, for look-at, the target. Gaze tags
// (avert-*, no-aversion, aversion, look-at) are interpreted by the planner (gaze/planner.hpp);
// gesture tags (nod, shake, tilt, eye-roll, look-up) are passed through to the motion layer
// with their numeric attributes (`<nod amp=10 dur=0.6>`: key "amp" = 10, "dur" = 0.6; units
// are the motion layer's to define, this layer does not interpret them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "../core/static_vector.hpp"
#include "../core/span.hpp"
#include "scene.hpp"

namespace s3gaze::gaze {

enum class tag_kind : std::uint8_t {
  avert_up,     ///< <avert-up>: aversions land above the partner; objects below get salience 0
  avert_down,   ///< <avert-down>
  avert_left,   ///< <avert-left>: the character's left (+X when facing +Z)
  avert_right,  ///< <avert-right>
  no_aversion,  ///< <no-aversion>: forced focus on the partner
  aversion,     ///< <aversion>: forced aversion
  look_at,      ///< <look-at:NAME>: look at a hotspot (or another agent) while active
  nod,          ///< gesture tags, for the motion layer
  shake,
  tilt,
  eye_roll,
  look_up,
  count_
};

inline constexpr std::size_t k_tag_kind_count = static_cast<std::size_t>(tag_kind::count_);

/// The tag's spelling in a script (without brackets); look_at is "look-at" (+ ":NAME").
constexpr const char* tag_name(tag_kind k) noexcept {
  switch (k) {
    case tag_kind::avert_up: return "avert-up";
    case tag_kind::avert_down: return "avert-down";
    case tag_kind::avert_left: return "avert-left";
    case tag_kind::avert_right: return "avert-right";
    case tag_kind::no_aversion: return "no-aversion";
    case tag_kind::aversion: return "aversion";
    case tag_kind::look_at: return "look-at";
    case tag_kind::nod: return "nod";
    case tag_kind::shake: return "shake";
    case tag_kind::tilt: return "tilt";
    case tag_kind::eye_roll: return "eye-roll";
    case tag_kind::look_up: return "look-up";
    case tag_kind::count_: break;
  }
  return "?";
}

/// kind from its spelling; false when unknown.
inline bool tag_from_name(const char* s, std::size_t n, tag_kind& out) noexcept {
  for (std::size_t i = 0; i < k_tag_kind_count; ++i) {
    const char* nm = tag_name(static_cast<tag_kind>(i));
    if (std::strlen(nm) == n && std::strncmp(nm, s, n) == 0) {
      out = static_cast<tag_kind>(i);
      return true;
    }
  }
  return false;
}

constexpr bool is_gesture(tag_kind k) noexcept {
  return k == tag_kind::nod || k == tag_kind::shake || k == tag_kind::tilt ||
         k == tag_kind::eye_roll || k == tag_kind::look_up;
}
constexpr bool is_directional(tag_kind k) noexcept {
  return k == tag_kind::avert_up || k == tag_kind::avert_down || k == tag_kind::avert_left ||
         k == tag_kind::avert_right;
}

/// A numeric tag attribute, `key=value`.
struct tag_attribute {
  fixed_name key;
  float value = 0.0f;
};

inline constexpr std::size_t k_max_tag_attributes = 4;

/// A tag with its times.
struct tag_span {
  tag_kind kind = tag_kind::no_aversion;
  int agent = -1;           ///< agent (index in the scene) whose line holds the tag
  int target_hotspot = -1;  ///< look-at: hotspot index, or -1
  int target_agent = -1;    ///< look-at: agent index (looking at another character), or -1
  double start_s = 0.0;     ///< inclusive
  double end_s = 0.0;       ///< exclusive
  static_vector<tag_attribute, k_max_tag_attributes> attributes;
  int line = 0, column = 0;  ///< where the opening tag is in the script (1-based; 0 = n/a)

  bool active(double t_s) const noexcept { return t_s >= start_s && t_s < end_s; }
  /// Attribute value by key, or `fallback`.
  float attribute(const char* key, float fallback) const noexcept {
    for (const tag_attribute& a : attributes)
      if (a.key.equals(key, std::strlen(key))) return a.value;
    return fallback;
  }
};

/// Tags in force for one agent at one time, as the planner sees them.
struct active_tags {
  bool no_aversion = false;
  bool aversion = false;
  bool up = false, down = false, left = false, right = false;
  int look_hotspot = -1;  ///< innermost (latest-starting) look-at on a hotspot, or -1
  int look_agent = -1;    ///< look-at on an agent, or -1
  bool any_directional() const noexcept { return up || down || left || right; }
};

/// Collects the gaze tags of `agent` active at time t. O(number of tags).
inline active_tags tags_at(span<const tag_span> tags, int agent, double t_s) noexcept {
  active_tags a;
  double look_start = -1e300;
  for (const tag_span& s : tags) {
    if (s.agent != agent || !s.active(t_s)) continue;
    switch (s.kind) {
      case tag_kind::avert_up: a.up = true; break;
      case tag_kind::avert_down: a.down = true; break;
      case tag_kind::avert_left: a.left = true; break;
      case tag_kind::avert_right: a.right = true; break;
      case tag_kind::no_aversion: a.no_aversion = true; break;
      case tag_kind::aversion: a.aversion = true; break;
      case tag_kind::look_at:
        if (s.start_s >= look_start) {
          look_start = s.start_s;
          a.look_hotspot = s.target_hotspot;
          a.look_agent = s.target_agent;
        }
        break;
      default: break;
    }
  }
  return a;
}

}  // namespace s3gaze::gaze
