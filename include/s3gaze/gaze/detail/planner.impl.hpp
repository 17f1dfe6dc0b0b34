// SPDX-License-Identifier: MIT
// gaze/detail/planner.impl.hpp: bodies of gaze::planner (included by gaze/planner.hpp).
#pragma once

#include <cmath>
#include <cstring>

namespace s3gaze::gaze {

template <class Config>
status planner<Config>::init(const scene_type& sc, span<const tag_span> tags, std::uint64_t seed,
                             const planner_params& params) noexcept {
  m_scene = nullptr;
  const status st = sc.validate();
  if (st != status::ok) return st;
  if (!(params.frame_rate_hz > 0.0) || !(params.capture_hold_s >= 0.0) ||
      !(params.mutual_reaction_s >= 0.0) || !(params.partner_min_speech_s >= 0.0) ||
      !(params.turn_bridge_s >= 0.0) || !(params.cognitive_window_s >= 0.0) ||
      !(params.capture_unreachable_hold_s >= 0.0) || !(params.reach_cos >= -1.0f && params.reach_cos <= 1.0f))
    return status::invalid_argument;
  m_scene = &sc;
  const status ts = set_tags(tags);
  if (ts != status::ok) {
    m_scene = nullptr;
    return ts;
  }
  m_params = params;
  m_seed = seed;
  reset();
  return status::ok;
}

template <class Config>
status planner<Config>::set_tags(span<const tag_span> tags) noexcept {
  if (!m_scene) return status::not_initialized;
  const int na = static_cast<int>(m_scene->agents.size());
  const int nh = static_cast<int>(m_scene->hotspots.size());
  for (const tag_span& t : tags) {
    if (t.agent < 0 || t.agent >= na) return status::out_of_range;
    if (t.target_hotspot >= nh || t.target_agent >= na) return status::out_of_range;
    if (!std::isfinite(t.start_s) || !std::isfinite(t.end_s)) return status::non_finite;
    if (t.end_s < t.start_s) return status::invalid_argument;
  }
  m_tags = tags;
  return status::ok;
}

template <class Config>
void planner<Config>::reset() noexcept {
  m_frame = 0;
  if (!m_scene) return;
  pose_agents(0.0);
  const rng root(m_seed);
  for (std::size_t a = 0; a < k_max_agents; ++a) {
    agent_state& s = m_agents[a];
    s = agent_state{};
    s.sm.reset();
    s.r = root.fork(k_agent_stream + a);
    if constexpr (detail::has_seed<state_machine_type>::value) s.sm.seed(root.fork(k_hold_stream + a).next_u64());
    if (a < m_scene->agents.size()) {
      s.partner = m_scene->default_partner(a);
      s.tgt_agent = s.partner;
      s.last_point = focus_point(a);
    }
  }
  for (std::size_t h = 0; h < k_max_hotspots; ++h) m_sal_prev[h] = m_sal[h] = 0.0f, m_jump[h] = false;
}

template <class Config>
void planner<Config>::pose_agents(double t) noexcept {
  for (std::size_t a = 0; a < m_scene->agents.size(); ++a) m_posed[a] = m_scene->agent_at(a, t);
}

template <class Config>
vec3 planner<Config>::focus_point(std::size_t a) const noexcept {
  const agent_state& s = m_agents[a];
  const agent& me = m_posed[a];
  if (s.partner < 0) return me.eye_midpoint() + me.forward() * 1.5f;
  const agent& p = m_posed[static_cast<std::size_t>(s.partner)];
  switch (s.focus_part) {
    case 1: return p.left_eye();
    case 2: return p.right_eye();
    case 3: return p.mouth();
    default: return p.eye_midpoint();
  }
}

template <class Config>
vec3 planner<Config>::current_point(std::size_t a, double t) const noexcept {
  const agent_state& s = m_agents[a];
  if (s.mode == target_kind::focus) return focus_point(a);
  if (s.tgt_hotspot >= 0) return m_scene->hotspots[static_cast<std::size_t>(s.tgt_hotspot)].position_at(t);
  if (s.tgt_agent >= 0) return m_posed[static_cast<std::size_t>(s.tgt_agent)].eye_midpoint();
  return s.amb_point;
}

template <class Config>
bool planner<Config>::opposite(std::size_t a, const active_tags& tags, const vec3& p) const noexcept {
  if (!tags.any_directional()) return false;
  const agent_state& s = m_agents[a];
  const vec3 eye = m_posed[a].eye_midpoint();
  const vec3 partner = s.partner >= 0 ? m_posed[static_cast<std::size_t>(s.partner)].eye_midpoint()
                                      : eye + m_posed[a].forward();
  const sight_frame f = sight_frame::toward(eye, partner);
  const float e = f.elevation(eye, p), l = f.lateral(eye, p);
  return (tags.up && e <= 0.0f) || (tags.down && e >= 0.0f) || (tags.left && l <= 0.0f) ||
         (tags.right && l >= 0.0f);
}

template <class Config>
bool planner<Config>::reachable(std::size_t a, const vec3& p) const noexcept {
  const agent& me = m_posed[a];
  const vec3 d = p - me.eye_midpoint();
  const float x = d.x(), z = d.z();
  const float n = std::sqrt(x * x + z * z);
  if (!(n > 1e-6f)) return true;  // straight above or below: the head's pitch decides
  const vec3 f = me.forward();
  return f.x() * x + f.z() * z >= m_params.reach_cos * n;
}

template <class Config>
void planner<Config>::begin_walk_step(std::size_t a, const active_tags& tags, double t) noexcept {
  agent_state& s = m_agents[a];
  const agent& me = m_posed[a];
  const vec3 eye = me.eye_midpoint();
  const vec3 partner = s.partner >= 0 ? m_posed[static_cast<std::size_t>(s.partner)].eye_midpoint()
                                      : eye + me.forward() * 1.5f;
  const double dur = m_walk.fixation(s.r);
  std::size_t k = 0;
  for (std::size_t h = 0; h < m_scene->hotspots.size(); ++h) {
    if (!(m_sal[h] > 0.0f)) continue;
    const vec3 p = m_scene->hotspots[h].position_at(t);
    if (opposite(a, tags, p) || !reachable(a, p)) continue;
    walk_candidate c;
    c.point = p;
    c.salience = m_sal[h];
    c.hotspot = static_cast<int>(h);
    m_cand[k++] = c;
  }
  if (m_params.other_agent_salience > 0.0f) {
    for (std::size_t b = 0; b < m_scene->agents.size(); ++b) {
      if (b == a || static_cast<int>(b) == s.partner) continue;
      const vec3 p = m_posed[b].eye_midpoint();
      if (opposite(a, tags, p) || !reachable(a, p)) continue;
      walk_candidate c;
      c.point = p;
      c.salience = m_params.other_agent_salience;
      c.agent = static_cast<int>(b);
      m_cand[k++] = c;
    }
  }
  aversion_direction dir;
  if (tags.any_directional()) {
    aversion_direction set[4];
    std::uint64_t n = 0;
    if (tags.up) set[n++] = aversion_direction::up;
    if (tags.down) set[n++] = aversion_direction::down;
    if (tags.left) set[n++] = aversion_direction::left;
    if (tags.right) set[n++] = aversion_direction::right;
    dir = set[s.r.uniform_int(n)];
  } else {
    const std::int64_t win = static_cast<std::int64_t>(m_params.cognitive_window_s * m_params.frame_rate_hz + 0.5);
    const bool cognitive = s.speaking && s.turn_start >= 0 && (m_frame - s.turn_start) < win;
    dir = m_params.ambient.draw_direction(cognitive, s.r);
  }
  const std::size_t amb = k;
  m_cand[k++] = m_params.ambient.draw(eye, partner, dir, static_cast<double>(me.style.aversion_amplitude),
                                      m_params.ambient_salience, s.r);
  std::size_t idx = m_walk.choose(eye, s.last_point, span<const walk_candidate>(m_cand, k), dur, s.r, m_scratch);
  if (idx >= k) idx = amb;
  const walk_candidate& c = m_cand[idx];
  s.tgt_agent = c.agent;
  s.tgt_hotspot = c.hotspot;
  s.amb_dir = c.direction;
  s.amb_point = c.point;
  s.fixation_end_s = t + dur;
}

template <class Config>
float planner<Config>::style_remap(float p, float f) noexcept {
  if (f == 1.0f) return p;
  if (!(f > 0.0f)) return 0.0f;
  if (p >= 1.0f) return 1.0f;
  return static_cast<float>(1.0 - det_pow(1.0 - static_cast<double>(p), static_cast<double>(f)));
}

template <class Config>
bool planner<Config>::override_rules(std::size_t a, const active_tags& tags, double t, choice& c) noexcept {
  agent_state& s = m_agents[a];
  if (tags.look_hotspot >= 0 || tags.look_agent >= 0) {  // rule 1
    c.mode = target_kind::look_at;
    c.hotspot = tags.look_hotspot;
    c.agent = tags.look_hotspot >= 0 ? -1 : tags.look_agent;
    s.capture_hotspot = -1;
    return true;
  }
  if (tags.no_aversion) {  // rule 2
    c.mode = target_kind::focus;
    return true;
  }
  if (tags.aversion) {
    c.mode = target_kind::avert;
    return true;
  }
  // rule 3: scene capture
  const float tau = m_params.capture_tau;
  if (s.capture_hotspot >= 0 &&
      (t >= s.capture_until_s || !(m_sal[static_cast<std::size_t>(s.capture_hotspot)] > tau) ||
       (t >= s.capture_until_s - m_params.capture_hold_s + m_params.capture_unreachable_hold_s &&
        !reachable(a, m_scene->hotspots[static_cast<std::size_t>(s.capture_hotspot)].position_at(t)))))
    s.capture_hotspot = -1;
  int best = -1;
  float best_s = -1.0f;
  for (std::size_t h = 0; h < m_scene->hotspots.size(); ++h) {
    if (!m_jump[h] || !(m_sal[h] > best_s)) continue;
    if (opposite(a, tags, m_scene->hotspots[h].position_at(t))) continue;
    best = static_cast<int>(h);
    best_s = m_sal[h];
  }
  if (best >= 0 && best != s.capture_hotspot) {
    s.capture_hotspot = best;
    s.capture_until_s = t + m_params.capture_hold_s;
  }
  if (s.capture_hotspot >= 0) {
    c.mode = target_kind::look_at;
    c.hotspot = s.capture_hotspot;
    return true;
  }
  return false;
}

template <class Config>
target_kind planner<Config>::conversation_rules(std::size_t a, float pe, target_kind prev_mode) noexcept {
  agent_state& s = m_agents[a];
  if (s.overridden) s.sm.force(pe > 0.5f, pe);  // resume after an override at the current p'
  bool mutual = false;  // rule 5
  if (!s.speaking && prev_mode == target_kind::avert && s.partner >= 0) {
    const agent_state& sp = m_agents[static_cast<std::size_t>(s.partner)];
    const std::int64_t react = static_cast<std::int64_t>(m_params.mutual_reaction_s * m_params.frame_rate_hz + 0.5);
    mutual = sp.speaking && sp.mode == target_kind::focus && sp.partner == static_cast<int>(a) &&
             sp.focus_partner_since > s.aversion_start && m_frame - sp.focus_partner_since >= react;
  }
  if (s.partner_changed || mutual) {  // rules 4, 5
    s.sm.force(false, pe);
    return target_kind::focus;
  }
  if (s.overridden) return s.sm.averted() ? target_kind::avert : target_kind::focus;
  return s.sm.step(pe) ? target_kind::avert : target_kind::focus;  // rule 6
}

template <class Config>
bool planner<Config>::choose_target(std::size_t a, const choice& c, target_kind prev_mode, int prev_ta, int prev_th,
                                    const active_tags& tags, double t) noexcept {
  agent_state& s = m_agents[a];
  const std::int64_t n = m_frame;
  bool new_target = false;
  s.mode = c.mode;
  if (c.mode == target_kind::focus) {
    const bool fresh = prev_mode != target_kind::focus || prev_ta != s.partner || s.partner_changed;
    s.tgt_agent = s.partner;
    s.tgt_hotspot = -1;
    if (fresh) s.focus_partner_since = n;
    if (m_params.focus == focus_mode::eyes_mouth) {
      if (fresh || t >= s.fixation_end_s) {
        const double w[3] = {0.4, 0.4, 0.2};
        s.focus_part = 1 + static_cast<int>(s.r.categorical(span<const double>(w, 3)));
        s.fixation_end_s = t + m_walk.fixation(s.r);
        new_target = true;
      }
    } else {
      s.focus_part = 0;
      new_target = fresh;
    }
  } else {
    s.focus_partner_since = -1;
    if (c.mode == target_kind::avert) {
      if (prev_mode != target_kind::avert) s.aversion_start = n;
      const vec3 cur = current_point(a, t);
      const bool leave = prev_mode != target_kind::avert || t >= s.fixation_end_s || opposite(a, tags, cur) ||
                         (s.tgt_hotspot >= 0 && !reachable(a, cur));
      if (leave) {
        begin_walk_step(a, tags, t);
        new_target = true;
      }
    } else {  // look_at
      s.tgt_agent = c.agent;
      s.tgt_hotspot = c.hotspot;
      new_target = prev_mode != target_kind::look_at || prev_ta != c.agent || prev_th != c.hotspot;
    }
  }
  return new_target;
}

template <class Config>
void planner<Config>::write_output(std::size_t a, float p, bool new_target, const vec3& pt, output& out) const noexcept {
  const agent_state& s = m_agents[a];
  agent_gaze& o = out.agents[a];
  o.p_avert = p;
  o.kind = s.mode;
  o.partner = s.partner;
  o.target_agent = s.tgt_agent;
  o.target_hotspot = s.tgt_hotspot;
  o.ambient_direction = s.amb_dir;
  o.point = pt;
  o.new_target = new_target;
  o.state = (s.mode == target_kind::focus ||
             (s.mode == target_kind::look_at && s.tgt_agent >= 0 && s.tgt_agent == s.partner))
                ? 0
                : 1;
}

// One agent at frame m_frame: the style remap of p, the override rules 1-3, else the
// conversation rules 4-6 (state machine), then the target of the chosen mode.
template <class Config>
void planner<Config>::process(std::size_t a, const input& in, output& out) noexcept {
  agent_state& s = m_agents[a];
  const double t = static_cast<double>(m_frame) / m_params.frame_rate_hz;
  const active_tags tags = tags_at(m_tags, static_cast<int>(a), t);

  float p = in.p_avert[a];
  if (!(p >= 0.0f)) p = 0.0f;  // also NaN
  if (p > 1.0f) p = 1.0f;
  const float pe = style_remap(p, m_scene->agents[a].style.aversion_frequency);

  const target_kind prev_mode = s.mode;
  const int prev_ta = s.tgt_agent, prev_th = s.tgt_hotspot;
  choice c;
  const bool override_now = override_rules(a, tags, t, c);
  if (!override_now) c.mode = conversation_rules(a, pe, prev_mode);
  const bool new_target = choose_target(a, c, prev_mode, prev_ta, prev_th, tags, t);
  s.overridden = override_now;
  const vec3 pt = current_point(a, t);
  s.last_point = pt;
  write_output(a, p, new_target, pt, out);
}

template <class Config>
status planner<Config>::step(const input& in, output& out) noexcept {
  if (!m_scene) return status::not_initialized;
  const std::size_t na = m_scene->agents.size();
  const std::int64_t n = m_frame;
  const double t = static_cast<double>(n) / m_params.frame_rate_hz;
  pose_agents(t);
  const std::int64_t min_frames =
      static_cast<std::int64_t>(m_params.partner_min_speech_s * m_params.frame_rate_hz + 0.5);
  const std::int64_t bridge = static_cast<std::int64_t>(m_params.turn_bridge_s * m_params.frame_rate_hz + 0.5);

  for (std::size_t h = 0; h < m_scene->hotspots.size(); ++h) {
    m_sal[h] = m_scene->hotspots[h].salience_at(t);
    m_jump[h] = n > 0 && !(m_sal_prev[h] > m_params.capture_tau) && m_sal[h] > m_params.capture_tau;
  }
  for (std::size_t a = 0; a < na; ++a) {
    agent_state& s = m_agents[a];
    s.was_speaking = s.speaking;
    s.speaking = in.speaking[a] != 0;
    if (s.speaking) {
      if (!s.was_speaking) {
        s.run_start = n;
        if (s.turn_start < 0 || n - s.last_speech > bridge) s.turn_start = n;
      }
      s.last_speech = n;
    }
    s.established = s.speaking && n - s.run_start >= min_frames;
    if (s.established) s.established_last = n;
  }
  for (std::size_t a = 0; a < na; ++a) {
    agent_state& s = m_agents[a];
    int np = s.partner;
    int best = -1;
    std::int64_t best_key = -1;
    for (std::size_t b = 0; b < na; ++b) {
      if (b == a) continue;
      const agent_state& o = m_agents[b];
      // listener: the established speaker whose run began last; speaker: the most recent
      // established speaker among the others (the previous speaker)
      const std::int64_t key = !s.speaking ? (o.established ? o.run_start : -1) : o.established_last;
      if (key > best_key) {
        best_key = key;
        best = static_cast<int>(b);
      }
    }
    if (best >= 0 && best_key >= 0) np = best;
    s.partner_changed = np != s.partner;
    s.partner = np;
  }
  out.frame = n;
  out.t_s = t;
  for (std::size_t a = 0; a < na; ++a)
    if (m_agents[a].speaking) process(a, in, out);
  for (std::size_t a = 0; a < na; ++a)
    if (!m_agents[a].speaking) process(a, in, out);
  for (std::size_t a = na; a < k_max_agents; ++a) out.agents[a] = agent_gaze{};
  for (std::size_t h = 0; h < m_scene->hotspots.size(); ++h) m_sal_prev[h] = m_sal[h];
  ++m_frame;
  return status::ok;
}

template <class Config>
gaze_target planner<Config>::target_of(const output& o, std::size_t a) const noexcept {
  gaze_target g;
  const agent_gaze& f = o.agents[a];
  g.t_s = o.t_s;
  g.point = f.point;
  g.kind = f.kind;
  g.target_agent = f.target_agent;
  g.target_hotspot = f.target_hotspot;
  if (f.target_hotspot >= 0 && m_scene) {
    g.name = m_scene->hotspots[static_cast<std::size_t>(f.target_hotspot)].name;
  } else if (f.target_agent >= 0 && m_scene) {
    g.name = m_scene->agents[static_cast<std::size_t>(f.target_agent)].name;
  } else {
    char buf[24] = "ambient-";
    const char* d = to_string(f.ambient_direction);
    std::strncat(buf, d, sizeof(buf) - std::strlen(buf) - 1);
    g.name = fixed_name(buf);
  }
  return g;
}

}  // namespace s3gaze::gaze
