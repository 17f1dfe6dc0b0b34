// SPDX-License-Identifier: MIT
// io/scene.hpp: loading a scene description (JSON) into gaze::scene, plus the media paths
// the pipeline needs (per-agent audio / transcript / RTTM speaker, script, mix, fps).
//
// Schema: docs/scene-schema.md. Every problem is reported as io::error{file, where,
// problem}: JSON syntax errors with "line L, column C"; semantic problems (non-finite
// numbers, salience outside [0,1], key times going backwards, unknown or duplicate names,
// unknown fields, wrong types, capacity) with the JSON pointer of the offending value
// ("/hotspots/2/keys/1/salience"). Paths are resolved relative to the scene file with
// io::resolve_relative.
#pragma once

#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "../gaze/scene.hpp"
#include "error.hpp"
#include "file.hpp"

namespace s3gaze::io {

/// Media of one agent (paths already resolved against the scene file's directory).
struct agent_media {
  std::string audio;         ///< WAV of this agent's voice ("" = none; e.g. only a mix)
  std::string transcript;    ///< Whisper JSON ("" = none)
  std::string rttm_speaker;  ///< speaker label of this agent in the RTTM of the mix ("" = none)
  int channel = -1;          ///< 0-based channel of `audio` that is this agent's voice; -1 = average all
};

/// A loaded scene file.
template <class Scene = gaze::scene<>>
struct scene_file {
  Scene scene;
  std::vector<agent_media> media;  ///< one per agent, same order as scene.agents
  std::string script;              ///< tagged script path, "" = none
  std::string mix;                 ///< mixed recording (WAV) path, "" = none
  std::string rttm;                ///< diarization (RTTM) of the mix, "" = none
  double fps = 30.0;               ///< output frame rate (default 30)
  bool has_fps = false;            ///< fps given in the file
  std::string path;                ///< the scene file itself
  nlohmann::json document;         ///< the parsed JSON (extension fields live in "extensions")
};

namespace detail {

inline std::string json_parse_problem(const char* what) {
  // nlohmann: "[json.exception.parse_error.101] parse error at line 1, column 5: syntax ..."
  std::string w(what);
  const auto col = w.find("column ");
  if (col != std::string::npos) {
    const auto colon = w.find(": ", col);
    if (colon != std::string::npos) return w.substr(colon + 2);
  }
  const auto br = w.find("] ");
  return br != std::string::npos ? w.substr(br + 2) : w;
}

/// Parses JSON text; on a syntax error returns where = "line L, column C".
inline result<nlohmann::json> parse_json_text(const std::string& text, const std::string& file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t off = e.byte > 0 ? e.byte - 1 : 0;
    return make_error(file, line_column(text, off), json_parse_problem(e.what()));
  } catch (const nlohmann::json::out_of_range& e) {
    // number overflow ("number overflow parsing '1e999'"): locate the literal in the text
    std::string w(e.what());
    const auto q1 = w.find('\''), q2 = w.rfind('\'');
    if (q1 != std::string::npos && q2 > q1) {
      const std::string lit = w.substr(q1 + 1, q2 - q1 - 1);
      const auto at = text.find(lit);
      return make_error(file, at != std::string::npos ? line_column(text, at) : std::string(),
                        "number " + lit + " is not finite (overflows a double)");
    }
    return make_error(file, "", json_parse_problem(e.what()));
  } catch (const std::exception& e) {
    return make_error(file, "", e.what());
  }
}

/// Small helper that reads typed values and remembers the first error.
struct json_reader {
  std::string file;
  std::optional<error> err;

  bool fail(const std::string& where, const std::string& problem) {
    if (!err) err = make_error(file, where, problem);
    return false;
  }
  bool number(const nlohmann::json& j, const std::string& where, double& out) {
    if (!j.is_number()) return fail(where, "expected a number");
    out = j.get<double>();
    if (!std::isfinite(out)) return fail(where, "number is not finite");
    return true;
  }
  bool number_f(const nlohmann::json& j, const std::string& where, float& out) {
    double d = 0.0;
    if (!number(j, where, d)) return false;
    if (std::fabs(d) > 3.0e38) return fail(where, "number is not finite as a float");
    out = static_cast<float>(d);
    return true;
  }
  bool vec3(const nlohmann::json& j, const std::string& where, s3gaze::vec3& out) {
    if (!j.is_array() || j.size() != 3) return fail(where, "expected an array of 3 numbers");
    for (std::size_t i = 0; i < 3; ++i) {
      float v = 0.0f;
      if (!number_f(j[i], where + "/" + std::to_string(i), v)) return false;
      out[static_cast<Eigen::Index>(i)] = v;
    }
    return true;
  }
  bool string(const nlohmann::json& j, const std::string& where, std::string& out) {
    if (!j.is_string()) return fail(where, "expected a string");
    out = j.get<std::string>();
    return true;
  }
  bool name(const nlohmann::json& j, const std::string& where, gaze::fixed_name& out) {
    std::string s;
    if (!string(j, where, s)) return false;
    if (s.empty()) return fail(where, "name is empty");
    if (!out.assign(s.data(), s.size()))
      return fail(where, "name '" + s + "' is longer than " +
                             std::to_string(gaze::fixed_name::k_capacity - 1) + " bytes");
    return true;
  }
  bool only_keys(const nlohmann::json& obj, const std::string& where,
                 std::initializer_list<const char*> keys) {
    if (!obj.is_object()) return fail(where, "expected an object");
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) return fail(where + "/" + it.key(), "unknown field '" + it.key() + "'");
    }
    return true;
  }
  /// A key list (agents' and hotspots' "keys"): a non-empty array of at most `max_keys`
  /// objects {t, position, FIELD}, times not going backwards, a position in the first key;
  /// a later key that omits position or FIELD holds the previous key's. `read_field(json,
  /// where, value)` reads FIELD into the key's `member`. Appends to `keys` (empty on entry).
  template <class Key, class T, class Keys, class ReadField>
  bool key_list(const nlohmann::json& ks, const std::string& where, std::size_t max_keys, const char* field,
                T Key::*member, Keys& keys, ReadField&& read_field) {
    if (!ks.is_array() || ks.empty()) return fail(where, "expected a non-empty array of keys");
    if (ks.size() > max_keys)
      return fail(where, std::to_string(ks.size()) + " keys, but this build allows at most " +
                             std::to_string(max_keys) + " (compile-time maximum)");
    for (std::size_t k = 0; k < ks.size(); ++k) {
      const std::string wk = where + "/" + std::to_string(k);
      if (!only_keys(ks[k], wk, {"t", "position", field})) return false;
      Key key;
      if (!ks[k].contains("t")) return fail(wk + "/t", "missing field 't'");
      if (!number(ks[k]["t"], wk + "/t", key.t_s)) return false;
      if (k > 0 && key.t_s < keys[k - 1].t_s)
        return fail(wk + "/t", "time " + std::to_string(key.t_s) + " s goes backwards (previous key at " +
                                   std::to_string(keys[k - 1].t_s) + " s)");
      if (ks[k].contains("position")) {
        if (!vec3(ks[k]["position"], wk + "/position", key.position)) return false;
      } else if (k > 0) {
        key.position = keys[k - 1].position;
      } else {
        return fail(wk + "/position", "the first key needs a position");
      }
      if (ks[k].contains(field)) {
        if (!read_field(ks[k][field], wk + "/" + field, key.*member)) return false;
      } else if (k > 0) {
        key.*member = keys[k - 1].*member;
      }
      keys.push_back(key);
    }
    return true;
  }
};

}  // namespace detail

/// Parses scene JSON text. `file` is used in error messages and as the base of relative
/// paths.
template <class Scene = gaze::scene<>>
result<scene_file<Scene>> parse_scene(const std::string& text, const std::string& file) {
  auto parsed = detail::parse_json_text(text, file);
  if (!parsed) return parsed.err();
  scene_file<Scene> out;
  out.path = file;
  out.document = std::move(parsed.value());
  const nlohmann::json& doc = out.document;
  detail::json_reader r{file, {}};
  auto bad = [&]() -> result<scene_file<Scene>> { return *r.err; };

  if (!r.only_keys(doc, "", {"agents", "hotspots", "script", "mix", "rttm", "fps", "extensions",
                             "version", "description"}))
    return bad();
  auto path_field = [&](const nlohmann::json& obj, const char* key, const std::string& where,
                        std::string& dst) {
    if (!obj.contains(key)) return true;
    std::string s;
    if (!r.string(obj.at(key), where + "/" + key, s)) return false;
    if (s.empty()) return r.fail(where + "/" + key, "path is empty");
    dst = resolve_relative(file, s);
    return true;
  };
  if (!path_field(doc, "script", "", out.script) || !path_field(doc, "mix", "", out.mix) ||
      !path_field(doc, "rttm", "", out.rttm))
    return bad();
  if (doc.contains("fps")) {
    if (!r.number(doc["fps"], "/fps", out.fps)) return bad();
    if (!(out.fps > 0.0) || out.fps > 1000.0)
      return make_error(file, "/fps", "fps must be in (0, 1000]");
    out.has_fps = true;
  }
  if (doc.contains("extensions") && !doc["extensions"].is_object())
    return make_error(file, "/extensions", "expected an object");

  // ---- agents
  if (!doc.contains("agents")) return make_error(file, "/agents", "missing field 'agents'");
  const nlohmann::json& agents = doc["agents"];
  if (!agents.is_array() || agents.empty())
    return make_error(file, "/agents", "expected a non-empty array of agents");
  if (agents.size() > Scene::k_max_agents)
    return make_error(file, "/agents",
                      std::to_string(agents.size()) + " agents, but this build allows at most " +
                          std::to_string(Scene::k_max_agents) + " (compile-time maximum)");
  std::vector<std::string> partner_names(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::string w = "/agents/" + std::to_string(i);
    const nlohmann::json& ja = agents[i];
    if (!r.only_keys(ja, w, {"name", "position", "facing", "keys", "rig", "style", "audio",
                             "transcript", "rttm_speaker", "partner", "extensions", "channel"}))
      return bad();
    gaze::agent a;
    if (!ja.contains("name")) return make_error(file, w + "/name", "missing field 'name'");
    if (!r.name(ja["name"], w + "/name", a.name)) return bad();
    for (std::size_t j = 0; j < out.scene.agents.size(); ++j)
      if (out.scene.agents[j].name == a.name)
        return make_error(file, w + "/name", std::string("duplicate agent name '") +
                                                 a.name.c_str() + "'");
    auto& akeys = out.scene.agent_keys[i];
    if (ja.contains("keys")) {
      // A moving agent: keys {t, position, facing}; position/facing then live in the keys.
      if (ja.contains("position") || ja.contains("facing"))
        return make_error(file, w + "/keys", "a moving agent gives 'position' and 'facing' in its keys, not beside them");
      const bool keys_ok = r.key_list(ja["keys"], w + "/keys", Scene::k_max_keys, "facing", &gaze::agent_key::facing, akeys,
                                      [&](const nlohmann::json& j, const std::string& wf, s3gaze::vec3& facing) {
                                        if (!r.vec3(j, wf, facing)) return false;
                                        const float n = facing.norm();
                                        if (!(n > 1e-6f)) return r.fail(wf, "facing must not be zero");
                                        facing /= n;
                                        return true;
                                      });
      if (!keys_ok) return bad();
      a.position = akeys[0].position;
      a.facing = akeys[0].facing;
    } else {
      if (!ja.contains("position"))
        return make_error(file, w + "/position", "missing field 'position' (or 'keys' for a moving agent)");
      if (!r.vec3(ja["position"], w + "/position", a.position)) return bad();
      if (ja.contains("facing")) {
        if (!r.vec3(ja["facing"], w + "/facing", a.facing)) return bad();
        const float n = a.facing.norm();
        if (!(n > 1e-6f)) return make_error(file, w + "/facing", "facing must not be zero");
        a.facing /= n;
      }
    }
    if (ja.contains("rig")) {
      const nlohmann::json& jr = ja["rig"];
      const std::string wr = w + "/rig";
      if (!r.only_keys(jr, wr, {"pivot_from_eyes", "interocular", "mouth_from_eyes"}))
        return bad();
      if (jr.contains("pivot_from_eyes") &&
          !r.vec3(jr["pivot_from_eyes"], wr + "/pivot_from_eyes", a.rig.pivot_from_eyes))
        return bad();
      if (jr.contains("mouth_from_eyes") &&
          !r.vec3(jr["mouth_from_eyes"], wr + "/mouth_from_eyes", a.rig.mouth_from_eyes))
        return bad();
      if (jr.contains("interocular")) {
        if (!r.number_f(jr["interocular"], wr + "/interocular", a.rig.interocular_m)) return bad();
        if (!(a.rig.interocular_m > 0.0f) || a.rig.interocular_m > 0.5f)
          return make_error(file, wr + "/interocular", "interocular must be in (0, 0.5] m");
      }
    }
    if (ja.contains("style")) {
      const nlohmann::json& js = ja["style"];
      const std::string ws = w + "/style";
      if (!r.only_keys(js, ws, {"aversion_frequency", "aversion_amplitude"})) return bad();
      if (js.contains("aversion_frequency")) {
        if (!r.number_f(js["aversion_frequency"], ws + "/aversion_frequency",
                        a.style.aversion_frequency))
          return bad();
        if (a.style.aversion_frequency < 0.0f || a.style.aversion_frequency > 10.0f)
          return make_error(file, ws + "/aversion_frequency", "must be in [0, 10]");
      }
      if (js.contains("aversion_amplitude")) {
        if (!r.number_f(js["aversion_amplitude"], ws + "/aversion_amplitude",
                        a.style.aversion_amplitude))
          return bad();
        if (a.style.aversion_amplitude < 0.0f || a.style.aversion_amplitude > 5.0f)
          return make_error(file, ws + "/aversion_amplitude", "must be in [0, 5]");
      }
    }
    agent_media m;
    if (!path_field(ja, "audio", w, m.audio) || !path_field(ja, "transcript", w, m.transcript))
      return bad();
    if (ja.contains("channel")) {
      const nlohmann::json& jc = ja["channel"];
      if (!jc.is_number_integer() || jc.get<long long>() < 0 || jc.get<long long>() > 255)
        return make_error(file, w + "/channel", "expected a 0-based channel number (an integer in [0, 255])");
      if (m.audio.empty()) return make_error(file, w + "/channel", "'channel' picks a channel of 'audio', and this agent has no 'audio'");
      m.channel = static_cast<int>(jc.get<long long>());
    }
    if (ja.contains("rttm_speaker") && !r.string(ja["rttm_speaker"], w + "/rttm_speaker",
                                                 m.rttm_speaker))
      return bad();
    if (ja.contains("partner") && !r.string(ja["partner"], w + "/partner", partner_names[i]))
      return bad();
    if (ja.contains("extensions") && !ja["extensions"].is_object())
      return make_error(file, w + "/extensions", "expected an object");
    out.scene.agents.push_back(a);
    out.media.push_back(std::move(m));
  }
  for (std::size_t i = 0; i < partner_names.size(); ++i) {
    if (partner_names[i].empty()) continue;
    const int p = out.scene.find_agent(partner_names[i].c_str(), partner_names[i].size());
    const std::string w = "/agents/" + std::to_string(i) + "/partner";
    if (p < 0) return make_error(file, w, "unknown agent '" + partner_names[i] + "'");
    if (static_cast<std::size_t>(p) == i) return make_error(file, w, "an agent cannot be its own partner");
    out.scene.agents[i].initial_partner = p;
  }

  // ---- hotspots
  if (doc.contains("hotspots")) {
    const nlohmann::json& hs = doc["hotspots"];
    if (!hs.is_array()) return make_error(file, "/hotspots", "expected an array");
    if (hs.size() > Scene::k_max_hotspots)
      return make_error(file, "/hotspots",
                        std::to_string(hs.size()) + " hotspots, but this build allows at most " +
                            std::to_string(Scene::k_max_hotspots) + " (compile-time maximum)");
    for (std::size_t i = 0; i < hs.size(); ++i) {
      const std::string w = "/hotspots/" + std::to_string(i);
      const nlohmann::json& jh = hs[i];
      if (!r.only_keys(jh, w, {"name", "position", "salience", "keys", "extensions"})) return bad();
      typename Scene::hotspot_type h;
      if (!jh.contains("name")) return make_error(file, w + "/name", "missing field 'name'");
      if (!r.name(jh["name"], w + "/name", h.name)) return bad();
      if (out.scene.find_hotspot(h.name.c_str()) >= 0)
        return make_error(file, w + "/name", std::string("duplicate hotspot name '") +
                                                 h.name.c_str() + "'");
      if (out.scene.find_agent(h.name.c_str()) >= 0)
        return make_error(file, w + "/name", std::string("hotspot name '") + h.name.c_str() +
                                                 "' is already an agent's name");
      auto read_salience = [&](const nlohmann::json& j, const std::string& ws, float& s) {
        if (!r.number_f(j, ws, s)) return false;
        if (s < 0.0f || s > 1.0f) return r.fail(ws, "salience " + std::to_string(s) + " outside [0, 1]");
        return true;
      };
      const bool has_keys = jh.contains("keys");
      if (has_keys == jh.contains("position"))
        return make_error(file, w, "a hotspot needs either 'position' (static) or 'keys'");
      if (!has_keys) {
        gaze::hotspot_key k;
        if (!r.vec3(jh["position"], w + "/position", k.position)) return bad();
        if (jh.contains("salience") && !read_salience(jh["salience"], w + "/salience", k.salience))
          return bad();
        h.keys.push_back(k);
      } else {
        if (jh.contains("salience"))
          return make_error(file, w + "/salience", "with 'keys', give salience in each key");
        if (!r.key_list(jh["keys"], w + "/keys", Scene::k_max_keys, "salience", &gaze::hotspot_key::salience, h.keys,
                        read_salience))
          return bad();
      }
      if (jh.contains("extensions") && !jh["extensions"].is_object())
        return make_error(file, w + "/extensions", "expected an object");
      out.scene.hotspots.push_back(h);
    }
  }
  const status st = out.scene.validate();
  if (st != status::ok) return make_error(file, "", std::string("invalid scene: ") + to_string(st));
  return out;
}

/// Reads and parses a scene file.
template <class Scene = gaze::scene<>>
result<scene_file<Scene>> load_scene(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.err();
  return parse_scene<Scene>(*text, path);
}

}  // namespace s3gaze::io
