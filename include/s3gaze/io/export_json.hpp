// SPDX-License-Identifier: MIT
// io/export_json.hpp: the s3gaze animation JSON ("format": "s3gaze-animation", "version": 1)
// and its reader. Schema: docs/output-formats.md, "JSON".
//
// Angles are written in degrees with 4 decimals (0.0001 deg = 1.7e-6 rad), positions in metres
// with 4 decimals (0.1 mm), p_avert / blink / speech / lid with 4 decimals. A round trip therefore
// reproduces angles within 1e-4 deg (plus float rounding) and the other values within 5e-5.
#pragma once

#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include "animation.hpp"
#include "file.hpp"

namespace s3gaze::io {

inline constexpr const char* k_animation_json_format = "s3gaze-animation";
inline constexpr int k_animation_json_version = 1;

namespace detail::exp {

/// The JSON text of `a` (see the declaration in animation.hpp).
template <class Flush>
bool emit_json(const animation& a, std::string& o, Flush&& flush) {
  auto vec = [&](const float* v, int n, double scale, int dec) {
    o += '[';
    for (int i = 0; i < n; ++i) {
      if (i) o += ',';
      append_fixed(o, static_cast<double>(v[i]) * scale, dec);
    }
    o += ']';
  };
  o += "{\n  \"format\": \"s3gaze-animation\",\n  \"version\": 1,\n";
  o += "  \"units\": {\"angles\": \"degrees\", \"positions\": \"metres\", \"time\": \"seconds\"},\n";
  o += "  \"conventions\": \"right-handed, Y up, characters face local +Z; head [pitch,yaw,roll] with "
       "R = Ry(yaw) Rx(pitch) Rz(roll); yaw + toward the character's left, pitch + downward, roll + top of "
       "head toward the character's right; eye [pitch,yaw] local to the head\",\n";
  o += "  \"fps\": ";
  append_fixed(o, a.fps, 6);
  o += ",\n  \"frame_count\": " + std::to_string(a.frame_count) + ",\n  \"duration_s\": ";
  append_fixed(o, a.duration_s(), 6);
  o += ",\n";
  if (!a.audio.empty()) o += "  \"audio\": " + json_string(a.audio) + ",\n";
  o += "  \"targets\": [";
  for (std::size_t i = 0; i < a.target_names.size(); ++i) o += (i ? ", " : "") + json_string(a.target_names[i]);
  o += "],\n  \"hotspots\": [";
  for (std::size_t i = 0; i < a.hotspots.size(); ++i) {
    o += i ? ",\n    " : "\n    ";
    o += "{\"name\": " + json_string(a.hotspots[i].name) + ", \"positions\": [";
    for (std::size_t k = 0; k < a.hotspots[i].positions.size(); ++k) {
      if (k) o += ',';
      vec(a.hotspots[i].positions[k].data(), 3, 1.0, 4);
    }
    o += "]}";
  }
  o += a.hotspots.empty() ? "],\n" : "\n  ],\n";
  o += "  \"agents\": [";
  for (std::size_t ai = 0; ai < a.agents.size(); ++ai) {
    const agent_track& t = a.agents[ai];
    o += ai ? ",\n    {\n" : "\n    {\n";
    o += "      \"name\": " + json_string(t.name) + ",\n";
    o += "      \"position\": ";
    vec(t.position.data(), 3, 1.0, 4);
    o += ",\n      \"facing_yaw_deg\": ";
    append_fixed(o, static_cast<double>(t.facing_yaw) * k_deg, 4);
    o += ",\n      \"eye_left_offset\": ";
    vec(t.eye_left_offset.data(), 3, 1.0, 4);
    o += ",\n      \"eye_right_offset\": ";
    vec(t.eye_right_offset.data(), 3, 1.0, 4);
    o += ",\n";
    if (!t.audio.empty()) o += "      \"audio\": " + json_string(t.audio) + ",\n";
    auto series = [&](const char* key, auto&& emit, bool last = false) {
      o += "      \"";
      o += key;
      o += "\": [";
      for (std::size_t k = 0; k < t.frames.size(); ++k) {
        if (k) o += ',';
        emit(t.frames[k]);
        if (o.size() >= k_flush_bytes && !flush(o)) return false;
      }
      o += last ? "]\n" : "],\n";
      return true;
    };
    const bool ok = series("head", [&](const agent_frame& f) { vec(f.head, 3, k_deg, 4); }) &&
                    series("eye_left", [&](const agent_frame& f) { vec(f.eye_left, 2, k_deg, 4); }) &&
                    series("eye_right", [&](const agent_frame& f) { vec(f.eye_right, 2, k_deg, 4); }) &&
                    series("look_at", [&](const agent_frame& f) { vec(f.look_at, 3, 1.0, 4); }) &&
                    series("state", [&](const agent_frame& f) { o += static_cast<char>('0' + (f.state ? 1 : 0)); }) &&
                    series("p_avert", [&](const agent_frame& f) { append_fixed(o, f.p_avert, 4); }) &&
                    series("blink", [&](const agent_frame& f) { append_fixed(o, f.blink, 4); }) &&
                    series("target", [&](const agent_frame& f) { append_int(o, f.target); }) &&
                    series("speech", [&](const agent_frame& f) { append_fixed(o, f.speech, 4); }) &&
                    series("lid", [&](const agent_frame& f) { vec(f.lid, 2, 1.0, 4); }, true);
    if (!ok) return false;
    o += "    }";
  }
  o += a.agents.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return flush(o);
}

}  // namespace detail::exp

inline result<std::string> encode_json(const animation& a, const export_options&) {
  if (auto v = validate(a); !v) return v.err();
  std::string o;
  o.reserve(256 + a.agents.size() * a.frame_count * 160);
  detail::exp::emit_json(a, o, [](std::string&) { return true; });
  return o;
}

namespace detail::exp {
using njson = nlohmann::json;

struct json_reader {
  const std::string& file;
  std::string where;  // JSON pointer of the first problem
  std::string problem;

  bool fail(const std::string& ptr, const std::string& what) {
    if (problem.empty()) {
      where = ptr;
      problem = what;
    }
    return false;
  }
  bool number(const njson& j, const std::string& ptr, double& out) {
    if (!j.is_number()) return fail(ptr, "expected a number");
    out = j.get<double>();
    if (!std::isfinite(out)) return fail(ptr, "non-finite number");
    return true;
  }
  bool fvec(const njson& j, const std::string& ptr, float* out, int n, double scale) {
    if (!j.is_array() || static_cast<int>(j.size()) != n)
      return fail(ptr, "expected an array of " + std::to_string(n) + " numbers");
    for (int i = 0; i < n; ++i) {
      double v;
      if (!number(j[static_cast<std::size_t>(i)], ptr + "/" + std::to_string(i), v)) return false;
      out[i] = static_cast<float>(v * scale);
    }
    return true;
  }
  const njson* member(const njson& obj, const std::string& ptr, const char* key, bool required) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) fail(ptr, std::string("missing member \"") + key + "\"");
      return nullptr;
    }
    return &*it;
  }
  // Per-frame array of `n` frames.
  const njson* frames(const njson& obj, const std::string& ptr, const char* key, std::size_t n, bool required) {
    const njson* j = member(obj, ptr, key, required);
    if (!j) return nullptr;
    if (!j->is_array() || j->size() != n) {
      fail(ptr + "/" + key, "expected an array of frame_count (" + std::to_string(n) + ") entries");
      return nullptr;
    }
    return j;
  }
};
}  // namespace detail::exp

inline result<animation> parse_animation_json(const std::string& text, const std::string& file) {
  using namespace detail::exp;
  njson root;
  try {
    root = njson::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    const auto p = what.find("parse error");
    return make_error(file, line_column(text, e.byte > 0 ? e.byte - 1 : 0),
                      p == std::string::npos ? what : what.substr(p));
  } catch (const std::exception& e) {
    return make_error(file, "", e.what());
  }
  json_reader r{file, {}, {}};
  animation a;
  auto done = [&]() -> result<animation> { return make_error(file, r.where, r.problem); };
  if (!root.is_object()) return make_error(file, "/", "expected a JSON object");
  const njson* fmt = r.member(root, "", "format", true);
  if (!fmt) return done();
  if (!fmt->is_string() || fmt->get<std::string>() != k_animation_json_format)
    return make_error(file, "/format", "not an s3gaze animation (expected \"s3gaze-animation\")");
  const njson* ver = r.member(root, "", "version", true);
  if (!ver) return done();
  if (!ver->is_number_integer() || ver->get<int>() != k_animation_json_version)
    return make_error(file, "/version", "unsupported version " + ver->dump() + " (this reader knows version 1)");
  double fps = 0, fc = 0;
  const njson* jf = r.member(root, "", "fps", true);
  if (!jf || !r.number(*jf, "/fps", fps)) return done();
  if (!(fps > 0)) return make_error(file, "/fps", "fps must be > 0");
  const njson* jc = r.member(root, "", "frame_count", true);
  if (!jc) return done();
  if (!jc->is_number_unsigned()) return make_error(file, "/frame_count", "expected a non-negative integer");
  fc = static_cast<double>(jc->get<std::uint64_t>());
  a.fps = fps;
  a.frame_count = jc->get<std::size_t>();
  (void)fc;
  if (const njson* au = r.member(root, "", "audio", false)) {
    if (!au->is_string()) return make_error(file, "/audio", "expected a string");
    a.audio = au->get<std::string>();
  }
  if (const njson* tg = r.member(root, "", "targets", false)) {
    if (!tg->is_array()) return make_error(file, "/targets", "expected an array of strings");
    for (std::size_t i = 0; i < tg->size(); ++i) {
      if (!(*tg)[i].is_string()) return make_error(file, "/targets/" + std::to_string(i), "expected a string");
      a.target_names.push_back((*tg)[i].get<std::string>());
    }
  }
  if (const njson* hs = r.member(root, "", "hotspots", false)) {
    if (!hs->is_array()) return make_error(file, "/hotspots", "expected an array");
    for (std::size_t i = 0; i < hs->size(); ++i) {
      const std::string p = "/hotspots/" + std::to_string(i);
      const njson& h = (*hs)[i];
      if (!h.is_object()) return make_error(file, p, "expected an object");
      hotspot_track ht;
      const njson* n = r.member(h, p, "name", true);
      if (!n) return done();
      if (!n->is_string()) return make_error(file, p + "/name", "expected a string");
      ht.name = n->get<std::string>();
      const njson* ps = r.member(h, p, "positions", true);
      if (!ps) return done();
      if (!ps->is_array()) return make_error(file, p + "/positions", "expected an array");
      for (std::size_t k = 0; k < ps->size(); ++k) {
        std::array<float, 3> v{};
        if (!r.fvec((*ps)[k], p + "/positions/" + std::to_string(k), v.data(), 3, 1.0)) return done();
        ht.positions.push_back(v);
      }
      a.hotspots.push_back(std::move(ht));
    }
  }
  const njson* ags = r.member(root, "", "agents", true);
  if (!ags) return done();
  if (!ags->is_array()) return make_error(file, "/agents", "expected an array");
  const double rad = 1.0 / k_deg;
  for (std::size_t i = 0; i < ags->size(); ++i) {
    const std::string p = "/agents/" + std::to_string(i);
    const njson& g = (*ags)[i];
    if (!g.is_object()) return make_error(file, p, "expected an object");
    agent_track t;
    const njson* n = r.member(g, p, "name", true);
    if (!n) return done();
    if (!n->is_string()) return make_error(file, p + "/name", "expected a string");
    t.name = n->get<std::string>();
    if (const njson* j = r.member(g, p, "position", false))
      if (!r.fvec(*j, p + "/position", t.position.data(), 3, 1.0)) return done();
    if (const njson* j = r.member(g, p, "facing_yaw_deg", false)) {
      double v;
      if (!r.number(*j, p + "/facing_yaw_deg", v)) return done();
      t.facing_yaw = static_cast<float>(v * rad);
    }
    if (const njson* j = r.member(g, p, "eye_left_offset", false))
      if (!r.fvec(*j, p + "/eye_left_offset", t.eye_left_offset.data(), 3, 1.0)) return done();
    if (const njson* j = r.member(g, p, "eye_right_offset", false))
      if (!r.fvec(*j, p + "/eye_right_offset", t.eye_right_offset.data(), 3, 1.0)) return done();
    if (const njson* j = r.member(g, p, "audio", false)) {
      if (!j->is_string()) return make_error(file, p + "/audio", "expected a string");
      t.audio = j->get<std::string>();
    }
    const std::size_t nf = a.frame_count;
    t.frames.assign(nf, pipeline::neutral_frame());
    const njson* head = r.frames(g, p, "head", nf, true);
    const njson* el = r.frames(g, p, "eye_left", nf, true);
    const njson* er = r.frames(g, p, "eye_right", nf, true);
    const njson* la = r.frames(g, p, "look_at", nf, true);
    const njson* st = r.frames(g, p, "state", nf, true);
    const njson* pa = r.frames(g, p, "p_avert", nf, true);
    const njson* bl = r.frames(g, p, "blink", nf, true);
    const njson* tg = r.frames(g, p, "target", nf, true);
    const njson* sp = r.frames(g, p, "speech", nf, false);
    const njson* ld = r.frames(g, p, "lid", nf, false);
    if (!r.problem.empty()) return done();
    for (std::size_t k = 0; k < nf; ++k) {
      agent_frame& f = t.frames[k];
      const std::string ks = "/" + std::to_string(k);
      if (!r.fvec((*head)[k], p + "/head" + ks, f.head, 3, rad) ||
          !r.fvec((*el)[k], p + "/eye_left" + ks, f.eye_left, 2, rad) ||
          !r.fvec((*er)[k], p + "/eye_right" + ks, f.eye_right, 2, rad) ||
          !r.fvec((*la)[k], p + "/look_at" + ks, f.look_at, 3, 1.0))
        return done();
      double v;
      if (!r.number((*st)[k], p + "/state" + ks, v)) return done();
      if (v != 0 && v != 1) return make_error(file, p + "/state" + ks, "state must be 0 or 1");
      f.state = static_cast<std::uint8_t>(v);
      if (!r.number((*pa)[k], p + "/p_avert" + ks, v)) return done();
      f.p_avert = static_cast<float>(v);
      if (!r.number((*bl)[k], p + "/blink" + ks, v)) return done();
      f.blink = static_cast<float>(v);
      if (!(*tg)[k].is_number_integer()) return make_error(file, p + "/target" + ks, "expected an integer");
      const long long ti = (*tg)[k].get<long long>();
      if (ti < -1 || ti >= static_cast<long long>(a.target_names.size()))
        return make_error(file, p + "/target" + ks,
                          "target " + std::to_string(ti) + " is not -1 or an index into \"targets\"");
      f.target = static_cast<std::int16_t>(ti);
      if (sp) {
        if (!r.number((*sp)[k], p + "/speech" + ks, v)) return done();
        f.speech = static_cast<float>(v);
      }
      if (ld) {
        if (!r.fvec((*ld)[k], p + "/lid" + ks, f.lid, 2, 1.0)) return done();
      } else {
        pipeline::set_lids(f);  // a file without lids: the law of its pitch and blink
      }
    }
    a.agents.push_back(std::move(t));
  }
  if (auto v = validate(a, file); !v) return v.err();
  return a;
}

inline result<animation> read_animation_json(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.err();
  return parse_animation_json(*text, path);
}

}  // namespace s3gaze::io
