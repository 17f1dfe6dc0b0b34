// SPDX-License-Identifier: MIT
// gaze/scene.hpp: the scene the planner looks around in: agents and salient hotspots.
//
// A scene holds up to MaxAgents characters and MaxHotspots objects, all in fixed-capacity
// storage (no heap), so it can live in a static or on the stack of an embedded target.
//
//  agent   name, `position` = world position of the point between the eyes with the head
//          neutral (metres), `facing` = neutral facing direction (unit, world), optional rig
//          offsets, optional style (how often / how far the character looks away).
//  hotspot name and keyframes {t, position, salience in [0,1]}, interpolated linearly in
//          time and held constant before the first / after the last key (one key = static).
//  agent keys  optional keyframes {t, position, facing} of an agent (scene::agent_keys[a]):
//          a moving agent. Position interpolated linearly, facing by normalised linear
//          interpolation, held before the first / after the last key; no keys = the agent's
//          static position/facing. scene::agent_at(a, t) is the agent posed at t.
//
// Keys may also be appended while streaming (pipeline::set_agent_pose / set_hotspot), which
// act exactly as the same keys given here at init (docs/engines.md, "A scene that changes
// while live").
//
// Conventions (docs/conventions.md): right-handed, Y up, a character faces its local +Z, its
// left is local +X (so with facing +Z the left eye is at +X). Metres, seconds.
//
// The JSON form and its loader are in io/scene.hpp (schema: docs/scene-schema.md); this
// header is core: no exceptions, no allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "../core/math.hpp"
#include "../core/static_vector.hpp"
#include "../core/status.hpp"

namespace s3gaze::gaze {

/// A short name stored inline (at most 31 bytes + NUL). Names of agents, hotspots, tags.
struct fixed_name {
  static constexpr std::size_t k_capacity = 32;
  char text[k_capacity]{};

  fixed_name() noexcept = default;
  /// From a NUL-terminated string; truncates silently (use assign() to detect that).
  fixed_name(const char* s) noexcept { (void)assign(s, s ? std::strlen(s) : 0); }  // NOLINT

  /// Sets the name; returns false (and leaves the name empty) when n >= k_capacity.
  bool assign(const char* s, std::size_t n) noexcept {
    text[0] = '\0';
    if (n >= k_capacity) return false;
    if (n) std::memcpy(text, s, n);
    text[n] = '\0';
    return true;
  }
  const char* c_str() const noexcept { return text; }
  std::size_t size() const noexcept { return std::strlen(text); }
  bool empty() const noexcept { return text[0] == '\0'; }
  bool equals(const char* s, std::size_t n) const noexcept {
    return n < k_capacity && std::strncmp(text, s, n) == 0 && text[n] == '\0';
  }
  bool operator==(const fixed_name& o) const noexcept { return std::strcmp(text, o.text) == 0; }
  bool operator!=(const fixed_name& o) const noexcept { return !(*this == o); }
};

/// Where the eyes and mouth sit on a character's head, in the head's local frame
/// (+Z forward, +Y up, +X the character's left), relative to the eye midpoint.
struct rig_offsets {
  /// Head pivot (the neck joint the head turns about) relative to the eye midpoint.
  vec3 pivot_from_eyes{0.0f, -0.09f, -0.08f};
  /// Distance between the two eye centres (metres).
  float interocular_m = 0.063f;
  /// Mouth centre relative to the eye midpoint.
  vec3 mouth_from_eyes{0.0f, -0.075f, 0.01f};
};

/// How a character looks away. Defaults reproduce the S3 behaviour.
struct agent_style {
  /// How often the character averts: p_avert is remapped to 1 - (1 - p)^f before the state
  /// machine sees it. 1 = unchanged, 0 = never averts (only overrides/scene capture move
  /// the gaze off the partner), 2 = roughly twice as eager.
  float aversion_frequency = 1.0f;
  /// Multiplier on the angular amplitude of ambient aversion targets (1 = calibrated).
  float aversion_amplitude = 1.0f;
};

/// A character.
struct agent {
  fixed_name name;
  vec3 position{0.0f, 1.6f, 0.0f};  ///< eye midpoint, head neutral (world, metres)
  vec3 facing{0.0f, 0.0f, 1.0f};    ///< neutral facing direction (world, unit)
  rig_offsets rig;
  agent_style style;
  /// Initial conversational partner (agent index), -1 = choose automatically (the agent
  /// most in front of this one).
  int initial_partner = -1;

  /// World axes of the neutral head: forward (facing, horizontalised), up (+Y), left.
  vec3 forward() const noexcept {
    vec3 f(facing.x(), 0.0f, facing.z());
    const float n = f.norm();
    return n > 1e-6f ? vec3(f / n) : vec3(0.0f, 0.0f, 1.0f);
  }
  vec3 left() const noexcept { return vec3(0.0f, 1.0f, 0.0f).cross(forward()); }
  /// World point of a head-local offset (neutral head).
  vec3 local_to_world(const vec3& local) const noexcept {
    return position + left() * local.x() + vec3(0.0f, 1.0f, 0.0f) * local.y() +
           forward() * local.z();
  }
  vec3 eye_midpoint() const noexcept { return position; }
  vec3 left_eye() const noexcept { return local_to_world(vec3(0.5f * rig.interocular_m, 0, 0)); }
  vec3 right_eye() const noexcept { return local_to_world(vec3(-0.5f * rig.interocular_m, 0, 0)); }
  vec3 mouth() const noexcept { return local_to_world(rig.mouth_from_eyes); }
  vec3 head_pivot() const noexcept { return local_to_world(rig.pivot_from_eyes); }
};

namespace detail {
// Keys sorted by t_s (non-decreasing): i = key at or before t (the last such), a = fraction
// toward key i+1 (0 when clamped). Held constant outside [first, last].
template <class Keys>
inline void locate_key(const Keys& keys, double t_s, std::size_t& i, float& a) noexcept {
  const std::size_t n = keys.size();
  a = 0.0f;
  if (t_s <= keys[0].t_s || n == 1) {
    i = 0;
    return;
  }
  if (t_s >= keys[n - 1].t_s) {
    i = n - 1;
    return;
  }
  std::size_t lo = 0, hi = n - 1;  // keys[lo].t <= t < keys[hi].t
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (keys[mid].t_s <= t_s) lo = mid;
    else hi = mid;
  }
  i = lo;
  const double span_s = keys[hi].t_s - keys[lo].t_s;
  a = span_s > 0.0 ? static_cast<float>((t_s - keys[lo].t_s) / span_s) : 0.0f;
}
}  // namespace detail

/// One keyframe of an agent's motion: where it stands and where it faces at t_s.
struct agent_key {
  double t_s = 0.0;
  vec3 position{0.0f, 1.6f, 0.0f};  ///< eye midpoint, head neutral (world, metres)
  vec3 facing{0.0f, 0.0f, 1.0f};    ///< neutral facing direction (world, unit)
};

/// One keyframe of a hotspot.
struct hotspot_key {
  double t_s = 0.0;
  vec3 position{0.0f, 0.0f, 0.0f};
  float salience = 0.5f;  ///< in [0, 1]
};

/// A salient scene object (a point), possibly moving and changing salience over time.
template <std::size_t MaxKeys = 64>
struct hotspot {
  fixed_name name;
  static_vector<hotspot_key, MaxKeys> keys;

  /// Linear interpolation between the surrounding keys; constant outside [first, last].
  /// Returns `fallback` when there are no keys.
  vec3 position_at(double t_s, const vec3& fallback = vec3::Zero()) const noexcept {
    if (keys.empty()) return fallback;
    std::size_t i;
    float a;
    locate(t_s, i, a);
    if (a <= 0.0f) return keys[i].position;
    return keys[i].position + (keys[i + 1].position - keys[i].position) * a;
  }
  float salience_at(double t_s) const noexcept {
    if (keys.empty()) return 0.0f;
    std::size_t i;
    float a;
    locate(t_s, i, a);
    if (a <= 0.0f) return keys[i].salience;
    return keys[i].salience + (keys[i + 1].salience - keys[i].salience) * a;
  }

 private:
  void locate(double t_s, std::size_t& i, float& a) const noexcept { detail::locate_key(keys, t_s, i, a); }
};

/// Agents and hotspots, fixed capacity.
template <std::size_t MaxAgents = 4, std::size_t MaxHotspots = 16, std::size_t MaxKeys = 64>
struct scene {
  static constexpr std::size_t k_max_agents = MaxAgents;
  static constexpr std::size_t k_max_hotspots = MaxHotspots;
  static constexpr std::size_t k_max_keys = MaxKeys;
  using hotspot_type = hotspot<MaxKeys>;

  static_vector<agent, MaxAgents> agents;
  static_vector<hotspot_type, MaxHotspots> hotspots;
  /// Keyframes of moving agents (agent_keys[a] for agents[a]); empty = static agent. With
  /// keys, agents[a].position/facing are ignored by agent_at() (the loader sets them to the
  /// first key's).
  static_vector<agent_key, MaxKeys> agent_keys[MaxAgents];

  /// agents[a] posed at time t: position and facing from its keys (interpolated as the
  /// header says), or as stored when it has none. a must be < agents.size().
  agent agent_at(std::size_t a, double t_s) const noexcept {
    agent g = agents[a];
    const auto& keys = agent_keys[a];
    if (keys.empty()) return g;
    std::size_t i;
    float w;
    detail::locate_key(keys, t_s, i, w);
    if (w <= 0.0f) {
      g.position = keys[i].position;
      g.facing = keys[i].facing;
      return g;
    }
    g.position = keys[i].position + (keys[i + 1].position - keys[i].position) * w;
    vec3 f = keys[i].facing + (keys[i + 1].facing - keys[i].facing) * w;
    const float n = f.norm();
    g.facing = n > 1e-6f ? vec3(f / n) : keys[i].facing;
    return g;
  }

  /// Index of the agent / hotspot with this name, or -1.
  int find_agent(const char* name, std::size_t n) const noexcept {
    for (std::size_t i = 0; i < agents.size(); ++i)
      if (agents[i].name.equals(name, n)) return static_cast<int>(i);
    return -1;
  }
  int find_agent(const char* name) const noexcept { return find_agent(name, std::strlen(name)); }
  int find_hotspot(const char* name, std::size_t n) const noexcept {
    for (std::size_t i = 0; i < hotspots.size(); ++i)
      if (hotspots[i].name.equals(name, n)) return static_cast<int>(i);
    return -1;
  }
  int find_hotspot(const char* name) const noexcept {
    return find_hotspot(name, std::strlen(name));
  }

  /// The partner an agent starts with: its initial_partner if set, else the other agent
  /// most in front of it at t = 0 (largest cosine between its forward axis and the direction to the
  /// other). -1 with a single agent.
  int default_partner(std::size_t a) const noexcept {
    if (a >= agents.size()) return -1;
    if (agents[a].initial_partner >= 0 &&
        static_cast<std::size_t>(agents[a].initial_partner) < agents.size() &&
        static_cast<std::size_t>(agents[a].initial_partner) != a)
      return agents[a].initial_partner;
    int best = -1;
    float best_c = -2.0f;
    const agent me = agent_at(a, 0.0);
    for (std::size_t b = 0; b < agents.size(); ++b) {
      if (b == a) continue;
      vec3 d = agent_at(b, 0.0).position - me.position;
      const float n = d.norm();
      const float c = n > 1e-6f ? me.forward().dot(d / n) : -1.0f;
      if (c > best_c) {
        best_c = c;
        best = static_cast<int>(b);
      }
    }
    return best;
  }

  /// Checks what the loader checks: finite numbers, saliences in [0,1], key times
  /// non-decreasing, agent key facings not zero, non-empty unique names, at least one agent.
  status validate() const noexcept {
    if (agents.empty()) return status::invalid_argument;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const agent& a = agents[i];
      if (a.name.empty()) return status::invalid_argument;
      if (!a.position.allFinite() || !a.facing.allFinite() || !a.rig.pivot_from_eyes.allFinite() ||
          !a.rig.mouth_from_eyes.allFinite() || !std::isfinite(a.rig.interocular_m) ||
          !std::isfinite(a.style.aversion_frequency) || !std::isfinite(a.style.aversion_amplitude))
        return status::non_finite;
      if (a.style.aversion_frequency < 0.0f || a.style.aversion_amplitude < 0.0f)
        return status::invalid_argument;
      for (std::size_t j = 0; j < i; ++j)
        if (agents[j].name == a.name) return status::invalid_argument;
      const auto& keys = agent_keys[i];
      for (std::size_t k = 0; k < keys.size(); ++k) {
        if (!std::isfinite(keys[k].t_s) || !keys[k].position.allFinite() || !keys[k].facing.allFinite())
          return status::non_finite;
        if (!(keys[k].facing.norm() > 1e-6f)) return status::invalid_argument;
        if (k > 0 && keys[k].t_s < keys[k - 1].t_s) return status::out_of_range;
      }
    }
    for (std::size_t i = agents.size(); i < MaxAgents; ++i)
      if (!agent_keys[i].empty()) return status::invalid_argument;
    for (std::size_t i = 0; i < hotspots.size(); ++i) {
      const hotspot_type& h = hotspots[i];
      if (h.name.empty() || h.keys.empty()) return status::invalid_argument;
      for (std::size_t j = 0; j < i; ++j)
        if (hotspots[j].name == h.name) return status::invalid_argument;
      for (std::size_t k = 0; k < h.keys.size(); ++k) {
        if (!std::isfinite(h.keys[k].t_s) || !h.keys[k].position.allFinite() ||
            !std::isfinite(h.keys[k].salience))
          return status::non_finite;
        if (h.keys[k].salience < 0.0f || h.keys[k].salience > 1.0f) return status::out_of_range;
        if (k > 0 && h.keys[k].t_s < h.keys[k - 1].t_s) return status::out_of_range;
      }
    }
    return status::ok;
  }
};

}  // namespace s3gaze::gaze
