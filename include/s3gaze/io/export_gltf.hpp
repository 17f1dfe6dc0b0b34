// SPDX-License-Identifier: MIT
// io/export_gltf.hpp: glTF 2.0, .gltf (+ .bin) and .glb (docs/output-formats.md, "glTF").
//
// Per agent a node chain <agent>_root (translation: head centre - (0, k_root_to_neck +
// k_neck_length, 0); rotation: facing about +Y) -> <agent>_neck (+k_root_to_neck in Y) ->
// <agent>_head (+k_neck_length in Y; animated rotation) -> <agent>_eye_L / <agent>_eye_R
// (eye offsets; animated rotations). Simple meshes hang under the head and eyes (a head
// ellipsoid, white eyeballs with dark pupils on +Z) so the file shows something in any viewer.
// One animation "conversation" with a LINEAR rotation channel per head and eye; rotations are
// unit quaternions (x, y, z, w): head R = Ry(yaw) Rx(pitch) Rz(roll), eye R = Ry(yaw) Rx(pitch).
// Blinks and gaze state are not in the glTF (use the JSON); they are listed per agent in
// node "extras" only as the agent name.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "animation.hpp"

namespace s3gaze::io {
namespace detail::exp {

struct gltf_builder {
  std::string bin;
  nlohmann::json views = nlohmann::json::array();
  nlohmann::json accessors = nlohmann::json::array();

  void align4() {
    while (bin.size() % 4) bin.push_back('\0');
  }
  int view(std::size_t offset, std::size_t length, int target) {
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (target) v["target"] = target;
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }
  // float data of `comps` components per element
  int floats(const std::vector<float>& data, int comps, const char* type, int target, bool minmax) {
    align4();
    const std::size_t off = bin.size();
    bin.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(float));  // little-endian hosts
    const int v = view(off, data.size() * sizeof(float), target);
    nlohmann::json acc = {{"bufferView", v}, {"componentType", 5126}, {"count", data.size() / comps}, {"type", type}};
    if (minmax) {
      std::vector<float> mn(static_cast<std::size_t>(comps), 0.f), mx(static_cast<std::size_t>(comps), 0.f);
      for (std::size_t i = 0; i < data.size(); ++i) {
        const std::size_t c = i % static_cast<std::size_t>(comps);
        if (i < static_cast<std::size_t>(comps) || data[i] < mn[c]) mn[c] = data[i];
        if (i < static_cast<std::size_t>(comps) || data[i] > mx[c]) mx[c] = data[i];
      }
      acc["min"] = mn;
      acc["max"] = mx;
    }
    accessors.push_back(acc);
    return static_cast<int>(accessors.size()) - 1;
  }
  int indices(const std::vector<std::uint16_t>& data) {
    align4();
    const std::size_t off = bin.size();
    bin.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(std::uint16_t));
    const int v = view(off, data.size() * sizeof(std::uint16_t), 34963);
    accessors.push_back({{"bufferView", v}, {"componentType", 5123}, {"count", data.size()}, {"type", "SCALAR"}});
    align4();
    return static_cast<int>(accessors.size()) - 1;
  }
};

/// Unit UV sphere: positions (= normals) and triangle indices.
inline void uv_sphere(int seg, int rings, std::vector<float>& pos, std::vector<std::uint16_t>& idx) {
  const double pi = 3.14159265358979323846;
  for (int r = 0; r <= rings; ++r) {
    const double th = pi * r / rings;
    for (int s = 0; s <= seg; ++s) {
      const double ph = 2 * pi * s / seg;
      double x = std::sin(th) * std::sin(ph), y = std::cos(th), z = std::sin(th) * std::cos(ph);
      const double n = std::sqrt(x * x + y * y + z * z);
      pos.push_back(static_cast<float>(x / n));
      pos.push_back(static_cast<float>(y / n));
      pos.push_back(static_cast<float>(z / n));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < seg; ++s) {
      const auto a0 = static_cast<std::uint16_t>(r * (seg + 1) + s), b0 = static_cast<std::uint16_t>(a0 + seg + 1);
      if (r != 0) {
        idx.push_back(a0); idx.push_back(b0); idx.push_back(static_cast<std::uint16_t>(a0 + 1));
      }
      if (r != rings - 1) {
        idx.push_back(static_cast<std::uint16_t>(a0 + 1)); idx.push_back(b0);
        idx.push_back(static_cast<std::uint16_t>(b0 + 1));
      }
    }
  }
}

inline bool little_endian_host() {
  const std::uint32_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

/// Builds the glTF JSON object and binary buffer (no buffer uri set).
inline result<std::pair<nlohmann::json, std::string>> build_gltf(const animation& a) {
  using nlohmann::json;
  if (auto v = validate(a); !v) return v.err();
  if (a.frame_count == 0) return make_error("", "frame_count", "glTF animation needs at least one frame");
  if (!little_endian_host()) return make_error("", "", "glTF export needs a little-endian host");
  gltf_builder b;
  // shared sphere mesh data
  std::vector<float> sp;
  std::vector<std::uint16_t> si;
  uv_sphere(20, 14, sp, si);
  const int acc_pos = b.floats(sp, 3, "VEC3", 34962, true);
  const int acc_nrm = b.floats(sp, 3, "VEC3", 34962, false);
  const int acc_idx = b.indices(si);
  json materials = json::array({
      {{"name", "skin"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.85, 0.68, 0.55, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}},
      {{"name", "sclera"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.95, 0.95, 0.95, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.3}}}},
      {{"name", "pupil"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.05, 0.05, 0.08, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.3}}}},
  });
  json meshes = json::array();
  for (int m = 0; m < 3; ++m) {
    static const char* names[] = {"head", "eyeball", "pupil"};
    meshes.push_back({{"name", names[m]},
                      {"primitives", json::array({{{"attributes", {{"POSITION", acc_pos}, {"NORMAL", acc_nrm}}},
                                                   {"indices", acc_idx},
                                                   {"material", m}}})}});
  }
  // time accessor
  std::vector<float> times(a.frame_count);
  for (std::size_t k = 0; k < a.frame_count; ++k) times[k] = static_cast<float>(frame_time(a, k));
  const int acc_time = b.floats(times, 1, "SCALAR", 0, true);

  json nodes = json::array();
  json scene_nodes = json::array();
  json channels = json::array();
  json samplers = json::array();
  auto add_node = [&](json n) {
    nodes.push_back(std::move(n));
    return static_cast<int>(nodes.size()) - 1;
  };
  auto qarr = [](const quatd& q) { return json::array({q.x, q.y, q.z, q.w}); };
  for (const agent_track& t : a.agents) {
    const std::string n = sanitize(t.name);
    // meshes: head ellipsoid centred slightly above/behind the rotation centre; eyes
    const int head_geo = add_node({{"name", n + "_head_geo"}, {"mesh", 0}, {"translation", {0.0, 0.02, 0.0}},
                                   {"scale", {0.075, 0.1, 0.085}}});
    int eye_nodes[2];
    for (int e = 0; e < 2; ++e) {
      const auto& off = e == 0 ? t.eye_left_offset : t.eye_right_offset;
      const std::string en = n + (e == 0 ? "_eye_L" : "_eye_R");
      const int ball = add_node({{"name", en + "_geo"}, {"mesh", 1}, {"scale", {0.012, 0.012, 0.012}}});
      const int pupil = add_node({{"name", en + "_pupil"}, {"mesh", 2}, {"translation", {0.0, 0.0, 0.0105}},
                                  {"scale", {0.005, 0.005, 0.003}}});
      eye_nodes[e] = add_node({{"name", en}, {"translation", {off[0], off[1], off[2]}}, {"children", {ball, pupil}}});
    }
    const int head = add_node({{"name", n + "_head"}, {"translation", {0.0, k_neck_length, 0.0}},
                               {"children", {head_geo, eye_nodes[0], eye_nodes[1]}}});
    const int neck = add_node({{"name", n + "_neck"}, {"translation", {0.0, k_root_to_neck, 0.0}}, {"children", {head}}});
    const int root = add_node({{"name", n + "_root"},
                               {"translation", {t.position[0], static_cast<double>(t.position[1]) - k_root_to_neck - k_neck_length, t.position[2]}},
                               {"rotation", qarr(qaxis(1, t.facing_yaw))},
                               {"children", {neck}},
                               {"extras", {{"agent", t.name}}}});
    scene_nodes.push_back(root);
    // animation data
    std::vector<float> qh, ql, qr;
    qh.reserve(a.frame_count * 4);
    ql.reserve(a.frame_count * 4);
    qr.reserve(a.frame_count * 4);
    auto push = [](std::vector<float>& v, quatd q) {
      // keep the quaternion hemisphere continuous (w >= 0 for these small rotations)
      if (q.w < 0) q = {-q.x, -q.y, -q.z, -q.w};
      v.push_back(static_cast<float>(q.x)); v.push_back(static_cast<float>(q.y));
      v.push_back(static_cast<float>(q.z)); v.push_back(static_cast<float>(q.w));
    };
    for (const agent_frame& f : t.frames) {
      push(qh, head_quat(f.head[0], f.head[1], f.head[2]));
      push(ql, eye_quat(f.eye_left[0], f.eye_left[1]));
      push(qr, eye_quat(f.eye_right[0], f.eye_right[1]));
    }
    const int targets[3] = {head, eye_nodes[0], eye_nodes[1]};
    const std::vector<float>* data[3] = {&qh, &ql, &qr};
    for (int c = 0; c < 3; ++c) {
      const int acc = b.floats(*data[c], 4, "VEC4", 0, false);
      samplers.push_back({{"input", acc_time}, {"output", acc}, {"interpolation", "LINEAR"}});
      channels.push_back({{"sampler", static_cast<int>(samplers.size()) - 1},
                          {"target", {{"node", targets[c]}, {"path", "rotation"}}}});
    }
  }
  b.align4();
  json g = {{"asset", {{"version", "2.0"}, {"generator", "s3gaze"}}},
            {"scene", 0},
            {"scenes", json::array({{{"name", "conversation"}, {"nodes", scene_nodes}}})},
            {"nodes", nodes},
            {"meshes", meshes},
            {"materials", materials},
            {"animations", json::array({{{"name", "conversation"}, {"channels", channels}, {"samplers", samplers}}})},
            {"accessors", b.accessors},
            {"bufferViews", b.views},
            {"buffers", json::array({{{"byteLength", b.bin.size()}}})}};
  return std::make_pair(std::move(g), std::move(b.bin));
}

}  // namespace detail::exp

inline result<gltf_files> encode_gltf(const animation& a, const std::string& bin_uri, const export_options& opt) {
  auto r = detail::exp::build_gltf(a);
  if (!r) return r.err();
  auto& [g, bin] = *r;
  gltf_files out;
  if (opt.gltf_embed_buffer) {
    g["buffers"][0]["uri"] = "data:application/octet-stream;base64," + detail::exp::base64(bin);
  } else {
    g["buffers"][0]["uri"] = bin_uri;
    out.bin = std::move(bin);
  }
  out.json = g.dump(1) + "\n";
  return out;
}

inline result<std::string> encode_glb(const animation& a, const export_options&) {
  auto r = detail::exp::build_gltf(a);
  if (!r) return r.err();
  auto& [g, bin] = *r;
  std::string js = g.dump();
  while (js.size() % 4) js.push_back(' ');
  while (bin.size() % 4) bin.push_back('\0');
  std::string o;
  auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) o.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  const std::size_t total = 12 + 8 + js.size() + 8 + bin.size();
  if (total > 0xffffffffu) return make_error("", "", "animation too large for a .glb (over 4 GiB)");
  u32(0x46546C67u);  // "glTF"
  u32(2);
  u32(static_cast<std::uint32_t>(total));
  u32(static_cast<std::uint32_t>(js.size()));
  u32(0x4E4F534Au);  // "JSON"
  o += js;
  u32(static_cast<std::uint32_t>(bin.size()));
  u32(0x004E4942u);  // "BIN\0"
  o += bin;
  return o;
}

}  // namespace s3gaze::io
