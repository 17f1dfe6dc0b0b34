// SPDX-License-Identifier: MIT
// Exporter tests: round trips, structure and conventions of every output format, atomic writes.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <s3gaze/core/math.hpp>
#include <s3gaze/io/animation.hpp>
#include <s3gaze/io/export_viewer.hpp>
#include <s3gaze_viewer_page.hpp>  // generated from viewer/dist/viewer.html

#include "synthetic.hpp"

namespace fs = std::filesystem;
using namespace s3gaze;
using s3gaze_test::synthetic_animation;

namespace {

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}
std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

// A fresh empty directory under the test's working directory.
fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::current_path() / ("export_test_" + name);
  std::error_code ec;
  fs::remove_all(d, ec);
  fs::create_directories(d);
  return d;
}
std::size_t temp_files_in(const fs::path& d) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}
std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// Independent rotation: Eigen's AngleAxis, composed as the conventions say.
Eigen::Matrix3d head_matrix(double pitch, double yaw, double roll) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  return (AngleAxisd(yaw, Vector3d::UnitY()) * AngleAxisd(pitch, Vector3d::UnitX()) *
          AngleAxisd(roll, Vector3d::UnitZ()))
      .toRotationMatrix();
}
Eigen::Matrix3d eye_matrix(double pitch, double yaw) { return head_matrix(pitch, yaw, 0.0); }

// Minimal XML well-formedness check: balanced, properly nested tags, quoted attributes,
// no stray '<' or '&' in text. Returns "" when well-formed, else a description.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  int roots = 0;
  while (i < s.size()) {
    if (s[i] == '<') {
      if (s.compare(i, 5, "<?xml") == 0) {
        const std::size_t e = s.find("?>", i);
        if (e == std::string::npos) return "unterminated XML declaration";
        i = e + 2;
        continue;
      }
      if (s.compare(i, 4, "<!--") == 0) {
        const std::size_t e = s.find("-->", i);
        if (e == std::string::npos) return "unterminated comment";
        i = e + 3;
        continue;
      }
      const bool closing = i + 1 < s.size() && s[i + 1] == '/';
      std::size_t j = i + (closing ? 2 : 1);
      std::string name;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '-' || s[j] == ':' || s[j] == '_'))
        name += s[j++];
      if (name.empty()) return "empty tag name at " + std::to_string(i);
      // attributes
      bool self_close = false;
      while (j < s.size() && s[j] != '>') {
        if (s[j] == '/' && j + 1 < s.size() && s[j + 1] == '>') {
          self_close = true;
          ++j;
          break;
        }
        if (s[j] == '=') {
          ++j;
          if (j >= s.size() || s[j] != '"') return "unquoted attribute in <" + name + ">";
          const std::size_t e = s.find('"', j + 1);
          if (e == std::string::npos) return "unterminated attribute";
          const std::string v = s.substr(j + 1, e - j - 1);
          if (v.find('<') != std::string::npos) return "'<' in attribute";
          j = e + 1;
          continue;
        }
        ++j;
      }
      if (j >= s.size()) return "unterminated tag <" + name;
      if (closing) {
        if (stack.empty() || stack.back() != name) return "mismatched </" + name + ">";
        stack.pop_back();
      } else if (!self_close) {
        if (stack.empty()) ++roots;
        stack.push_back(name);
      } else if (stack.empty()) {
        ++roots;
      }
      i = j + 1;
    } else {
      if (s[i] == '&') {
        const std::size_t e = s.find(';', i);
        if (e == std::string::npos || e - i > 6) return "bare '&' in text";
      }
      ++i;
    }
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (roots != 1) return "expected one root element, found " + std::to_string(roots);
  return "";
}

}  // namespace

TEST_CASE("format names and extensions", "[export]") {
  CHECK(*io::format_from_path("a/b/out.json") == io::format::json);
  CHECK(*io::format_from_path("out.CSV") == io::format::csv);
  CHECK(*io::format_from_path("out.livelink.csv") == io::format::livelink);
  CHECK(*io::format_from_path("out.arkit.csv") == io::format::arkit);
  CHECK(*io::format_from_path("x.bvh") == io::format::bvh);
  CHECK(*io::format_from_path("x.gltf") == io::format::gltf);
  CHECK(*io::format_from_path("x.glb") == io::format::glb);
  CHECK(*io::format_from_path("x.anim") == io::format::anim);
  CHECK(*io::format_from_path("x.svg") == io::format::svg);
  CHECK_FALSE(io::format_from_path("x.txt"));
  for (auto f : {io::format::json, io::format::csv, io::format::bvh, io::format::gltf, io::format::glb,
                 io::format::livelink, io::format::arkit, io::format::anim, io::format::svg})
    CHECK(*io::parse_format(io::to_string(f)) == f);
  auto bad = io::parse_format("fbx");
  REQUIRE_FALSE(bad);
  CHECK(bad.err().problem.find("fbx") != std::string::npos);
}

TEST_CASE("validate rejects inconsistent animations", "[export]") {
  auto a = synthetic_animation(10);
  REQUIRE(io::validate(a));
  auto b = a;
  b.agents[1].frames.pop_back();
  CHECK_FALSE(io::validate(b));
  b = a;
  b.agents[0].frames[3].head[1] = std::nanf("");
  auto r = io::validate(b, "out.json");
  REQUIRE_FALSE(r);
  CHECK(r.err().where == "agents[0].frames[3]");
  b = a;
  b.agents[0].frames[2].target = 9;
  CHECK_FALSE(io::validate(b));
  b = a;
  b.agents[1].name = "alice";
  CHECK_FALSE(io::validate(b));
  b = a;
  b.fps = 0;
  CHECK_FALSE(io::validate(b));
  b = a;
  b.hotspots[1].positions.resize(3);
  CHECK_FALSE(io::validate(b));
}

TEST_CASE("JSON round trip", "[export][json]") {
  const auto a = synthetic_animation(120, 30.0);
  auto text = io::encode_json(a);
  REQUIRE(text);
  auto j = nlohmann::json::parse(*text);
  CHECK(j["format"] == "s3gaze-animation");
  CHECK(j["version"] == 1);
  CHECK(j["fps"] == 30);
  CHECK(j["frame_count"] == 120);
  REQUIRE(j["agents"].size() == 2);
  CHECK(j["agents"][0]["head"].size() == 120);
  CHECK(j["agents"][0]["head"][0].size() == 3);
  CHECK(j["agents"][0]["eye_left"][0].size() == 2);
  // degrees in the file: compare one value against the source radians
  CHECK(j["agents"][1]["head"][17][1].get<double>() ==
        Approx(rad2deg(static_cast<double>(a.agents[1].frames[17].head[1]))).margin(1e-4));

  auto b = io::parse_animation_json(*text, "mem.json");
  REQUIRE(b);
  REQUIRE(b->frame_count == a.frame_count);
  REQUIRE(b->agents.size() == a.agents.size());
  CHECK(b->fps == a.fps);
  CHECK(b->target_names == a.target_names);
  CHECK(b->audio == a.audio);
  REQUIRE(b->hotspots.size() == 2);
  CHECK(b->hotspots[1].positions.size() == a.frame_count);
  // Tolerances: angles are written with 1e-4 deg resolution (half-step 5e-5 deg = 8.7e-7 rad)
  // plus float rounding (< 3e-8 rad at these magnitudes): 1e-6 rad. Metres and [0,1] values
  // have 1e-4 resolution: 5.1e-5.
  const double ta = 1e-6, tv = 5.1e-5;
  for (std::size_t g = 0; g < a.agents.size(); ++g) {
    const auto& x = a.agents[g];
    const auto& y = b->agents[g];
    CHECK(y.name == x.name);
    CHECK(y.audio == x.audio);
    CHECK(std::fabs(y.facing_yaw - x.facing_yaw) < ta);
    for (int i = 0; i < 3; ++i) {
      CHECK(std::fabs(y.position[static_cast<std::size_t>(i)] - x.position[static_cast<std::size_t>(i)]) < tv);
      CHECK(std::fabs(y.eye_left_offset[static_cast<std::size_t>(i)] - x.eye_left_offset[static_cast<std::size_t>(i)]) < tv);
    }
    std::size_t bad = 0;
    for (std::size_t k = 0; k < a.frame_count; ++k) {
      const auto& f = x.frames[k];
      const auto& h = y.frames[k];
      for (int i = 0; i < 3; ++i) bad += std::fabs(f.head[i] - h.head[i]) > ta;
      for (int i = 0; i < 2; ++i) bad += std::fabs(f.eye_left[i] - h.eye_left[i]) > ta;
      for (int i = 0; i < 2; ++i) bad += std::fabs(f.eye_right[i] - h.eye_right[i]) > ta;
      for (int i = 0; i < 3; ++i) bad += std::fabs(f.look_at[i] - h.look_at[i]) > tv;
      bad += f.state != h.state;
      bad += f.target != h.target;
      bad += std::fabs(f.p_avert - h.p_avert) > tv;
      bad += std::fabs(f.blink - h.blink) > tv;
      bad += std::fabs(f.speech - h.speech) > tv;
      for (int i = 0; i < 2; ++i) bad += std::fabs(f.lid[i] - h.lid[i]) > tv;
    }
    CHECK(bad == 0);
  }
  // Writing the read-back animation again gives the same text (the format is a fixed point).
  auto text2 = io::encode_json(*b);
  REQUIRE(text2);
  CHECK(*text2 == *text);
}

TEST_CASE("JSON reader: the documented version-1 example", "[export][json]") {
  const std::string path = std::string(S3GAZE_TEST_DATA_DIR) + "/export/example_v1.json";
  auto a = io::read_animation_json(path);
  REQUIRE(a);
  REQUIRE(a->frame_count == 3);
  REQUIRE(a->agents.size() == 1);
  CHECK(a->fps == 25.0);
  const auto& f = a->agents[0].frames[1];
  // file: head [pitch, yaw, roll] = [-5, 30, 2] deg, eye_left [10, -20] deg
  CHECK(f.head[0] == Approx(deg2rad(-5.0)).margin(1e-6));
  CHECK(f.head[1] == Approx(deg2rad(30.0)).margin(1e-6));
  CHECK(f.head[2] == Approx(deg2rad(2.0)).margin(1e-6));
  CHECK(f.eye_left[0] == Approx(deg2rad(10.0)).margin(1e-6));
  CHECK(f.eye_left[1] == Approx(deg2rad(-20.0)).margin(1e-6));
  CHECK(f.state == 1);
  CHECK(f.target == 1);
  CHECK(a->target_names[1] == "window");
  CHECK(a->agents[0].facing_yaw == Approx(deg2rad(180.0)).margin(1e-6));
  // speech is optional: absent -> 0
  CHECK(f.speech == 0.f);
  // lid is optional: absent -> the law of the frame's pitch and blink (10 deg down: 0.2; the
  // blink of frame 2 closes the lid).
  CHECK(f.lid[0] == Approx(0.2).margin(1e-6));
  CHECK(f.lid[1] == Approx(0.2).margin(1e-6));
  CHECK(a->agents[0].frames[0].lid[0] == 0.f);
  CHECK(a->agents[0].frames[2].lid[1] == Approx(1.0).margin(1e-6));
}

TEST_CASE("JSON reader errors name file, place and problem", "[export][json]") {
  auto bad_syntax = io::parse_animation_json("{\n  \"format\": \"s3gaze-animation\",\n  \"version\": 1,,\n}", "x.json");
  REQUIRE_FALSE(bad_syntax);
  CHECK(bad_syntax.err().file == "x.json");
  CHECK(bad_syntax.err().where.find("line 3") != std::string::npos);

  auto wrong = io::parse_animation_json(R"({"format":"other","version":1})", "x.json");
  REQUIRE_FALSE(wrong);
  CHECK(wrong.err().where == "/format");

  auto v2 = io::parse_animation_json(R"({"format":"s3gaze-animation","version":2})", "x.json");
  REQUIRE_FALSE(v2);
  CHECK(v2.err().where == "/version");

  auto text = *io::encode_json(synthetic_animation(4));
  auto j = nlohmann::json::parse(text);
  j["agents"][1].erase("blink");
  auto missing = io::parse_animation_json(j.dump(), "x.json");
  REQUIRE_FALSE(missing);
  CHECK(missing.err().where == "/agents/1");
  CHECK(missing.err().problem.find("blink") != std::string::npos);

  j = nlohmann::json::parse(text);
  j["agents"][1]["lid"][3] = {0.5};
  auto lid_shape = io::parse_animation_json(j.dump(), "x.json");
  REQUIRE_FALSE(lid_shape);
  CHECK(lid_shape.err().where.find("/agents/1/lid/3") == 0);

  j = nlohmann::json::parse(text);
  j["agents"][0]["head"][2] = {1, 2};
  auto shape = io::parse_animation_json(j.dump(), "x.json");
  REQUIRE_FALSE(shape);
  CHECK(shape.err().where == "/agents/0/head/2");

  j = nlohmann::json::parse(text);
  j["agents"][0]["target"][1] = 17;
  auto tgt = io::parse_animation_json(j.dump(), "x.json");
  REQUIRE_FALSE(tgt);
  CHECK(tgt.err().where == "/agents/0/target/1");

  auto nofile = io::read_animation_json("/nonexistent/dir/a.json");
  REQUIRE_FALSE(nofile);
  CHECK(nofile.err().file == "/nonexistent/dir/a.json");
}

TEST_CASE("CSV: a row per frame and agent", "[export][csv]") {
  const auto a = synthetic_animation(50);
  auto text = io::encode_csv(a);
  REQUIRE(text);
  auto ls = lines_of(*text);
  REQUIRE(ls.size() == 1 + 50 * 2);
  CHECK(ls[0] == io::k_csv_header);
  const std::size_t ncol = split(ls[0], ',').size();
  CHECK(ncol == 21);
  for (std::size_t i = 1; i < ls.size(); ++i) REQUIRE(split(ls[i], ',').size() == ncol);
  // row for frame 7, agent bob = line 1 + 7*2 + 1
  auto c = split(ls[1 + 7 * 2 + 1], ',');
  CHECK(c[0] == "7");
  CHECK(c[2] == "bob");
  CHECK(std::stod(c[4]) == Approx(rad2deg(static_cast<double>(a.agents[1].frames[7].head[1]))).margin(1e-4));
  CHECK(std::stoi(c[16]) == a.agents[1].frames[7].target);
  CHECK(c[17] == a.target_names[static_cast<std::size_t>(a.agents[1].frames[7].target)]);
  // The lids (last two columns): the frame's upper-lid closure per eye.
  CHECK(std::stod(c[19]) == Approx(a.agents[1].frames[7].lid[0]).margin(5e-5));
  CHECK(std::stod(c[20]) == Approx(a.agents[1].frames[7].lid[1]).margin(5e-5));
}

TEST_CASE("BVH parses back with the right channels and frames", "[export][bvh]") {
  const auto a = synthetic_animation(40, 25.0);
  auto text = io::encode_bvh(a);
  REQUIRE(text);
  auto ls = lines_of(*text);
  REQUIRE(!ls.empty());
  CHECK(ls[0] == "HIERARCHY");
  // Parse the hierarchy: joint names in order with their channels.
  std::vector<std::pair<std::string, std::vector<std::string>>> joints;
  int depth = 0, max_depth = 0;
  std::size_t li = 1;
  for (; li < ls.size(); ++li) {
    auto w = words(ls[li]);
    if (w.empty()) continue;
    if (w[0] == "MOTION") break;
    if (w[0] == "ROOT" || w[0] == "JOINT") joints.push_back({w[1], {}});
    if (w[0] == "{") max_depth = std::max(max_depth, ++depth);
    if (w[0] == "}") --depth;
    if (w[0] == "CHANNELS") {
      REQUIRE(!joints.empty());
      const int n = std::stoi(w[1]);
      REQUIRE(static_cast<int>(w.size()) == 2 + n);
      joints.back().second.assign(w.begin() + 2, w.end());
    }
  }
  CHECK(depth == 0);
  REQUIRE(li < ls.size());
  REQUIRE(joints.size() == 1 + 5 * 2);
  CHECK(joints[0].first == "scene");
  CHECK(joints[1].first == "alice_root");
  CHECK(joints[3].first == "alice_head");
  CHECK(joints[4].first == "alice_eye_L");
  CHECK(joints[5].first == "alice_eye_R");
  CHECK(joints[8].first == "bob_head");
  std::size_t channels = 0;
  for (auto& j : joints) channels += j.second.size();
  CHECK(channels == 3 + 15 * 2);
  CHECK(joints[3].second == std::vector<std::string>{"Yrotation", "Xrotation", "Zrotation"});
  auto fr = words(ls[li + 1]);
  REQUIRE(fr.size() == 2);
  CHECK(fr[0] == "Frames:");
  CHECK(std::stoul(fr[1]) == 40);
  auto ft = words(ls[li + 2]);
  REQUIRE(ft.size() == 3);
  CHECK(std::stod(ft[2]) == Approx(1.0 / 25.0).margin(1e-7));
  REQUIRE(ls.size() == li + 3 + 40);
  // channel offset of bob_head: scene 3 + alice 15 + bob root 3 + bob neck 3 = 24
  for (std::size_t k = 0; k < 40; ++k) {
    auto v = words(ls[li + 3 + k]);
    REQUIRE(v.size() == channels);
    const auto& f = a.agents[1].frames[k];
    CHECK(std::stod(v[24]) == Approx(rad2deg(static_cast<double>(f.head[1]))).margin(1e-4));  // Yrotation = yaw
    CHECK(std::stod(v[25]) == Approx(rad2deg(static_cast<double>(f.head[0]))).margin(1e-4));  // Xrotation = pitch
    CHECK(std::stod(v[26]) == Approx(rad2deg(static_cast<double>(f.head[2]))).margin(1e-4));  // Zrotation = roll
    // bob_root facing, constant
    CHECK(std::stod(v[18]) == Approx(rad2deg(static_cast<double>(a.agents[1].facing_yaw))).margin(1e-4));
  }
}

namespace {
struct gltf_doc {
  nlohmann::json j;
  std::string bin;
  // float data of accessor `i`
  std::vector<float> floats(int i) const {
    const auto& acc = j["accessors"][static_cast<std::size_t>(i)];
    const auto& view = j["bufferViews"][acc["bufferView"].get<std::size_t>()];
    const std::size_t comps = acc["type"] == "SCALAR" ? 1 : acc["type"] == "VEC3" ? 3 : acc["type"] == "VEC4" ? 4 : 0;
    const std::size_t n = acc["count"].get<std::size_t>() * comps;
    const std::size_t off = view["byteOffset"].get<std::size_t>() + acc.value("byteOffset", std::size_t{0});
    REQUIRE(acc["componentType"] == 5126);
    REQUIRE(off + n * 4 <= bin.size());
    std::vector<float> v(n);
    std::memcpy(v.data(), bin.data() + off, n * 4);
    return v;
  }
  int node(const std::string& name) const {
    for (std::size_t i = 0; i < j["nodes"].size(); ++i)
      if (j["nodes"][i]["name"] == name) return static_cast<int>(i);
    return -1;
  }
};

void check_gltf_content(const gltf_doc& d, const io::animation& a) {
  const auto& j = d.j;
  CHECK(j["asset"]["version"] == "2.0");
  REQUIRE(j["animations"].size() == 1);
  const auto& an = j["animations"][0];
  REQUIRE(an["channels"].size() == 3 * a.agents.size());
  // hierarchy root -> neck -> head -> eyes
  for (const auto& t : a.agents) {
    const int root = d.node(t.name + "_root"), neck = d.node(t.name + "_neck"), head = d.node(t.name + "_head");
    const int el = d.node(t.name + "_eye_L"), er = d.node(t.name + "_eye_R");
    REQUIRE(root >= 0);
    REQUIRE(neck >= 0);
    REQUIRE(head >= 0);
    REQUIRE(el >= 0);
    REQUIRE(er >= 0);
    auto has_child = [&](int p, int c) {
      for (const auto& x : j["nodes"][static_cast<std::size_t>(p)]["children"])
        if (x == c) return true;
      return false;
    };
    CHECK(has_child(root, neck));
    CHECK(has_child(neck, head));
    CHECK(has_child(head, el));
    CHECK(has_child(head, er));
  }
  // every channel: time input = frame times, output = the frame's quaternion
  for (std::size_t c = 0; c < an["channels"].size(); ++c) {
    const auto& ch = an["channels"][c];
    CHECK(ch["target"]["path"] == "rotation");
    const auto& s = an["samplers"][ch["sampler"].get<std::size_t>()];
    auto times = d.floats(s["input"].get<int>());
    auto q = d.floats(s["output"].get<int>());
    REQUIRE(times.size() == a.frame_count);
    REQUIRE(q.size() == 4 * a.frame_count);
    const std::string node = j["nodes"][ch["target"]["node"].get<std::size_t>()]["name"];
    const std::size_t g = c / 3;
    const auto& t = a.agents[g];
    std::size_t bad = 0;
    for (std::size_t k = 0; k < a.frame_count; ++k) {
      bad += std::fabs(times[k] - static_cast<float>(static_cast<double>(k) / a.fps)) > 1e-6f;
      const auto& f = t.frames[k];
      Eigen::Matrix3d want = node == t.name + "_head" ? head_matrix(f.head[0], f.head[1], f.head[2])
                             : node == t.name + "_eye_L" ? eye_matrix(f.eye_left[0], f.eye_left[1])
                                                         : eye_matrix(f.eye_right[0], f.eye_right[1]);
      Eigen::Quaterniond got(q[4 * k + 3], q[4 * k + 0], q[4 * k + 1], q[4 * k + 2]);  // file order x,y,z,w
      bad += std::fabs(got.norm() - 1.0) > 1e-6;
      // float storage: entries within 1e-6
      bad += (got.toRotationMatrix() - want).cwiseAbs().maxCoeff() > 1e-6;
    }
    CHECK(bad == 0);
  }
}
}  // namespace

TEST_CASE("glTF: hierarchy and rotation channels match the frames", "[export][gltf]") {
  const auto a = synthetic_animation(60);
  auto g = io::encode_gltf(a, "anim.bin");
  REQUIRE(g);
  gltf_doc d{nlohmann::json::parse(g->json), g->bin};
  CHECK(d.j["buffers"][0]["uri"] == "anim.bin");
  CHECK(d.j["buffers"][0]["byteLength"].get<std::size_t>() == g->bin.size());
  check_gltf_content(d, a);

  SECTION("embedded buffer") {
    io::export_options o;
    o.gltf_embed_buffer = true;
    auto e = io::encode_gltf(a, "", o);
    REQUIRE(e);
    CHECK(e->bin.empty());
    auto j = nlohmann::json::parse(e->json);
    CHECK(j["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0) == 0);
  }
}

TEST_CASE("glTF conventions: yaw + turns +Z toward +X, pitch + turns it down", "[export][gltf]") {
  io::animation a;
  a.fps = 10;
  a.frame_count = 3;
  std::vector<pipeline::agent_frame> fr(3, pipeline::neutral_frame());
  fr[1].head[1] = static_cast<float>(deg2rad(90.0));   // yaw 90
  fr[2].head[0] = static_cast<float>(deg2rad(90.0));   // pitch 90
  a.agents.emplace_back("solo", fr);
  auto g = io::encode_gltf(a, "x.bin");
  REQUIRE(g);
  gltf_doc d{nlohmann::json::parse(g->json), g->bin};
  const auto& an = d.j["animations"][0];
  auto q = d.floats(an["samplers"][0]["output"].get<int>());
  REQUIRE(q.size() == 12);
  // yaw 90 about +Y: q = (0, sin45, 0, cos45)
  CHECK(q[4] == Approx(0.0).margin(1e-6));
  CHECK(q[5] == Approx(std::sqrt(0.5)).margin(1e-6));
  CHECK(q[6] == Approx(0.0).margin(1e-6));
  CHECK(q[7] == Approx(std::sqrt(0.5)).margin(1e-6));
  Eigen::Quaterniond qy(q[7], q[4], q[5], q[6]), qp(q[11], q[8], q[9], q[10]);
  Eigen::Vector3d fwd = qy * Eigen::Vector3d::UnitZ();
  CHECK(fwd.x() == Approx(1.0).margin(1e-6));  // toward the character's left (+X)
  Eigen::Vector3d down = qp * Eigen::Vector3d::UnitZ();
  CHECK(down.y() == Approx(-1.0).margin(1e-6));  // pitch + is downward
}

TEST_CASE("GLB: header, chunks and the same content", "[export][gltf]") {
  const auto a = synthetic_animation(30);
  auto glb = io::encode_glb(a);
  REQUIRE(glb);
  const std::string& b = *glb;
  REQUIRE(b.size() > 28);
  auto u32 = [&](std::size_t off) {
    std::uint32_t v;
    std::memcpy(&v, b.data() + off, 4);
    return v;
  };
  CHECK(u32(0) == 0x46546C67u);
  CHECK(u32(4) == 2u);
  CHECK(u32(8) == b.size());
  const std::uint32_t jl = u32(12);
  CHECK(u32(16) == 0x4E4F534Au);
  CHECK(jl % 4 == 0);
  const std::uint32_t bl = u32(20 + jl);
  CHECK(u32(24 + jl) == 0x004E4942u);
  CHECK(bl % 4 == 0);
  CHECK(28 + jl + bl == b.size());
  gltf_doc d{nlohmann::json::parse(b.substr(20, jl)), b.substr(28 + jl, bl)};
  CHECK_FALSE(d.j["buffers"][0].contains("uri"));
  check_gltf_content(d, a);
}

TEST_CASE("Live Link Face CSV layout", "[export][livelink]") {
  const auto a = synthetic_animation(45, 30.0);
  auto text = io::encode_livelink(a, 0);
  REQUIRE(text);
  auto ls = lines_of(*text);
  REQUIRE(ls.size() == 46);
  auto h = split(ls[0], ',');
  REQUIRE(h.size() == 2 + 61);
  CHECK(h[0] == "Timecode");
  CHECK(h[1] == "BlendShapeCount");
  CHECK(h[2] == "EyeBlinkLeft");
  CHECK(h[3] == "EyeLookDownLeft");
  CHECK(h[53] == "TongueOut");
  const std::vector<std::string> tail(h.end() - 9, h.end());
  CHECK(tail == std::vector<std::string>{"HeadYaw", "HeadPitch", "HeadRoll", "LeftEyeYaw", "LeftEyePitch",
                                         "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"});
  for (std::size_t i = 1; i < ls.size(); ++i) {
    auto c = split(ls[i], ',');
    REQUIRE(c.size() == 63);
    CHECK(c[1] == "61");
    const auto& f = a.agents[0].frames[i - 1];
    CHECK(std::stod(c[54]) == Approx(f.head[1]).margin(1e-6));  // HeadYaw (radians)
    CHECK(std::stod(c[55]) == Approx(f.head[0]).margin(1e-6));  // HeadPitch
    CHECK(std::stod(c[57]) == Approx(f.eye_left[1]).margin(1e-6));
    // EyeBlink* = the lid's closure (>= the blink when looking down), EyeWide* its rise.
    CHECK(std::stod(c[2]) == Approx(std::max(0.f, f.lid[0])).margin(1e-6));
    CHECK(std::stod(c[9]) == Approx(std::max(0.f, f.lid[1])).margin(1e-6));
    CHECK(std::stod(c[8]) == Approx(std::max(0.f, -f.lid[0]) / motion::k_lid_raise_max).margin(1e-6));  // EyeWideLeft
    CHECK(std::stod(c[15]) == Approx(std::max(0.f, -f.lid[1]) / motion::k_lid_raise_max).margin(1e-6));
    for (std::size_t k = 2; k < 54; ++k) {
      const double v = std::stod(c[k]);
      CHECK((v >= 0 && v <= 1));
    }
  }
  // timecode: frame 31 at 30 fps is 00:00:01, frame 01
  CHECK(split(ls[32], ',')[0] == "00:00:01:01.000");
}

TEST_CASE("ARKit eye blendshape weights: golden angles", "[export][arkit]") {
  io::export_options o;  // ranges: yaw 30, up 25, down 25 deg
  pipeline::agent_frame f = pipeline::neutral_frame();
  f.eye_left[1] = static_cast<float>(deg2rad(15.0));    // left eye toward the character's left: out
  f.eye_right[1] = static_cast<float>(deg2rad(15.0));   // right eye toward the left: in (toward nose)
  f.eye_left[0] = static_cast<float>(deg2rad(-12.5));   // up
  f.eye_right[0] = static_cast<float>(deg2rad(50.0));   // down, saturates
  f.blink = 0.25f;
  pipeline::set_lids(f);
  auto b = io::compute_eye_blendshapes(f, o);
  // tolerance: float angle conversion, 1e-5
  CHECK(b.look_out_l == Approx(0.5).margin(1e-5));
  CHECK(b.look_in_l == 0.f);
  CHECK(b.look_in_r == Approx(0.5).margin(1e-5));
  CHECK(b.look_out_r == 0.f);
  CHECK(b.look_up_l == Approx(0.5).margin(1e-5));
  CHECK(b.look_down_l == 0.f);
  CHECK(b.look_down_r == 1.f);
  CHECK(b.look_up_r == 0.f);
  // Lids: left eye 12.5 deg up raises the lid by 0.8 x 12.5 / 50 = 0.2 (closure -0.2), and the
  // quarter blink closes a quarter of the rest: c = -0.2 + 1.2 x 0.25 = 0.1. Right eye 50 deg
  // down: the lid is closed by the gaze alone.
  CHECK(b.blink_l == Approx(0.1).margin(1e-5));
  CHECK(b.wide_l == 0.f);
  CHECK(b.blink_r == Approx(1.0).margin(1e-5));
  CHECK(b.wide_r == 0.f);
  // No blink: looking 12.5 deg up opens the lid wide by 0.2 / 0.56; 20 deg down lowers it 0.4.
  f.blink = 0.f;
  f.eye_right[0] = static_cast<float>(deg2rad(20.0));
  pipeline::set_lids(f);
  b = io::compute_eye_blendshapes(f, o);
  CHECK(b.blink_l == 0.f);
  CHECK(b.wide_l == Approx(0.2 / 0.56).margin(1e-5));
  CHECK(b.blink_r == Approx(0.4).margin(1e-5));
  CHECK(b.wide_r == 0.f);
  CHECK(b.look_down_r == Approx(0.8).margin(1e-5));

  const auto a = synthetic_animation(20);
  auto text = io::encode_arkit(a);
  REQUIRE(text);
  auto ls = lines_of(*text);
  REQUIRE(ls.size() == 1 + 20 * 2);
  CHECK(ls[0] == io::k_arkit_header);
  for (std::size_t i = 1; i < ls.size(); ++i) {
    auto c = split(ls[i], ',');
    REQUIRE(c.size() == 15);
    for (std::size_t k = 3; k < 15; ++k) CHECK((std::stod(c[k]) >= 0 && std::stod(c[k]) <= 1));
  }
}

TEST_CASE("Maya .anim has the curves and they rebuild the rotations", "[export][anim]") {
  const auto a = synthetic_animation(24, 24.0);
  auto text = io::encode_anim(a);
  REQUIRE(text);
  auto ls = lines_of(*text);
  CHECK(ls[0] == "animVersion 1.1;");
  CHECK(std::find(ls.begin(), ls.end(), "timeUnit film;") != ls.end());
  CHECK(std::find(ls.begin(), ls.end(), "angularUnit deg;") != ls.end());
  // collect curves: node.attr -> values
  std::map<std::string, std::vector<double>> curves;
  std::string cur;
  int braces = 0;
  for (const auto& l : ls) {
    auto w = words(l);
    if (w.empty()) continue;
    if (w[0] == "anim") {
      REQUIRE(w.size() == 7);
      cur = w[3] + "." + w[2];
      CHECK(curves.count(cur) == 0);
      curves[cur];
    } else if (l.find('{') != std::string::npos) {
      ++braces;
    } else if (l.find('}') != std::string::npos) {
      --braces;
    } else if (braces == 2) {  // inside keys { }
      REQUIRE(w.size() == 7);
      curves[cur].push_back(std::stod(w[1]));
    }
  }
  CHECK(braces == 0);
  REQUIRE(curves.size() == 2 * 3 * 3);
  for (const auto& c : curves) CHECK(c.second.size() == 24);
  // rotate order xyz: R = Rz(rz) Ry(ry) Rx(rx) must equal the s3gaze head rotation
  for (const auto& t : a.agents) {
    for (std::size_t k = 0; k < 24; ++k) {
      const auto& f = t.frames[k];
      const double rx = deg2rad(curves[t.name + "_head.rotateX"][k]);
      const double ry = deg2rad(curves[t.name + "_head.rotateY"][k]);
      const double rz = deg2rad(curves[t.name + "_head.rotateZ"][k]);
      using Eigen::AngleAxisd;
      Eigen::Matrix3d m = (AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                           AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                              .toRotationMatrix();
      // 1e-4 deg resolution in the file -> matrix entries within 1e-5
      CHECK((m - head_matrix(f.head[0], f.head[1], f.head[2])).cwiseAbs().maxCoeff() < 1e-5);
    }
  }
}

TEST_CASE("SVG timeline is well-formed and has a panel per agent", "[export][svg]") {
  const auto a = synthetic_animation(300);
  auto text = io::encode_svg(a);
  REQUIRE(text);
  CHECK(xml_problem(*text).empty());
  INFO(xml_problem(*text));
  CHECK(text->find("<g id=\"agent-alice\">") != std::string::npos);
  CHECK(text->find("<g id=\"agent-bob\">") != std::string::npos);
  std::size_t polylines = 0, pos = 0;
  while ((pos = text->find("<polyline", pos)) != std::string::npos) {
    ++polylines;
    ++pos;
  }
  CHECK(polylines == 5 * 2);  // p_avert, head yaw, head pitch, eye yaw L, eye yaw R per agent
  CHECK(xml_problem("<svg><g></svg>") != "");  // the checker itself can fail
  // names with markup characters are escaped
  auto b = synthetic_animation(10);
  b.agents[0].name = "a<b&c";
  auto t2 = io::encode_svg(b);
  REQUIRE(t2);
  CHECK(xml_problem(*t2).empty());
}

TEST_CASE("write_animation: atomic, no temporary files, failures leave files alone", "[export][atomic]") {
  const auto a = synthetic_animation(30);
  const fs::path d = fresh_dir("atomic");
  for (const char* name : {"o.json", "o.csv", "o.bvh", "o.gltf", "o.glb", "o.arkit.csv", "o.anim", "o.svg"}) {
    auto r = io::write_animation_files(a, (d / name).string());
    REQUIRE(r);
    for (const auto& p : *r) CHECK(fs::file_size(p) > 0);
  }
  CHECK(fs::exists(d / "o.bin"));
  auto ll = io::write_animation_files(a, (d / "o.livelink.csv").string());
  REQUIRE(ll);
  REQUIRE(ll->size() == 2);
  CHECK(fs::exists(d / "o_alice.livelink.csv"));
  CHECK(fs::exists(d / "o_bob.livelink.csv"));
  CHECK_FALSE(fs::exists(d / "o.livelink.csv"));
  CHECK(temp_files_in(d) == 0);
  // the JSON written to disk reads back
  auto back = io::read_animation_json((d / "o.json").string());
  REQUIRE(back);
  CHECK(back->frame_count == 30);

  // a bad animation: nothing changes on disk
  const std::string before = slurp(d / "o.json");
  auto bad = a;
  bad.agents[0].frames[5].blink = std::nanf("");
  for (const char* name : {"o.json", "o.gltf", "o.svg"}) {
    auto r = io::write_animation(bad, (d / name).string());
    REQUIRE_FALSE(r);
    CHECK(r.err().file == (d / name).string());
  }
  CHECK(slurp(d / "o.json") == before);
  CHECK(temp_files_in(d) == 0);

  // an unwritable place: error, no file, no temporary
  auto r = io::write_animation(a, (d / "missing_dir" / "x.json").string());
  REQUIRE_FALSE(r);
  CHECK_FALSE(fs::exists(d / "missing_dir"));
  CHECK(temp_files_in(d) == 0);

  // unknown extension
  auto u = io::write_animation(a, (d / "x.fbx").string());
  REQUIRE_FALSE(u);
  CHECK_FALSE(fs::exists(d / "x.fbx"));
  // explicit format overrides the extension
  REQUIRE(io::write_animation(a, (d / "explicit.txt").string(), io::format::csv));
  CHECK(slurp(d / "explicit.txt").rfind(io::k_csv_header, 0) == 0);
  fs::remove_all(d);
}

// Not run by default ([.]): writes the files the node-side checks use (glTF validator, viewer
// test) into $S3GAZE_EXPORT_FIXTURE_DIR or ./export_fixture. CTest runs it as a fixture.
TEST_CASE("write node-side fixtures", "[.][export-fixture]") {
  const char* env = std::getenv("S3GAZE_EXPORT_FIXTURE_DIR");
  const fs::path d = env ? fs::path(env) : fs::current_path() / "export_fixture";
  fs::create_directories(d);
  const auto a = synthetic_animation(240, 30.0);
  for (const char* name : {"fixture.json", "fixture.gltf", "fixture.glb", "fixture.svg", "fixture.bvh"})
    REQUIRE(io::write_animation(a, (d / name).string()));
  io::export_options o;
  o.gltf_embed_buffer = true;
  REQUIRE(io::write_animation(a, (d / "fixture_embedded.gltf").string(), io::format::gltf, o));
  REQUIRE(io::write_viewer_html((d / "viewer_empty.html").string(), s3gaze_viewer_page::page()));
  // The audio files the synthetic animation names: quiet 220 Hz tones, 8 kHz mono 16-bit.
  auto wav = [&](const std::string& name, double amp) {
    const std::uint32_t rate = 8000, n = static_cast<std::uint32_t>(a.duration_s() * rate);
    std::string w = "RIFF";
    auto u32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) w += static_cast<char>((v >> (8 * i)) & 0xff); };
    auto u16 = [&](std::uint16_t v) { w += static_cast<char>(v & 0xff); w += static_cast<char>(v >> 8); };
    u32(36 + 2 * n);
    w += "WAVEfmt ";
    u32(16); u16(1); u16(1); u32(rate); u32(2 * rate); u16(2); u16(16);
    w += "data";
    u32(2 * n);
    for (std::uint32_t i = 0; i < n; ++i)
      u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(amp * 32767 * std::sin(2 * k_pi * 220.0 * i / rate))));
    REQUIRE(io::atomic_write_file((d / name).string(), w));
  };
  wav(a.audio, 0.05);
  for (const auto& t : a.agents) wav(t.audio, 0.02);
  // after the audio: the page embeds it
  REQUIRE(io::write_viewer_html((d / "viewer.html").string(), s3gaze_viewer_page::page(), &a));
}

TEST_CASE("viewer page: embedded asset and the animation inside", "[export][viewer]") {
  const std::string page = s3gaze_viewer_page::page();
  REQUIRE(page.size() == s3gaze_viewer_page::k_size);
  CHECK(page.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(page.find("<!--S3GAZE_ANIMATION-->") != std::string::npos);
  CHECK(page.find("window.s3gaze") != std::string::npos);
  auto a = synthetic_animation(12);
  a.agents[0].name = "x</script><b>";  // must not end the JSON script element
  const std::string json = *io::encode_json(a);
  const std::string with = io::viewer_page_with_json(page, json);
  const std::string open_tag = "<script type=\"application/json\" id=\"s3gaze-animation\">";
  const std::size_t at = with.find(open_tag);
  REQUIRE(at != std::string::npos);
  const std::size_t end = with.find("</script>", at);
  REQUIRE(end != std::string::npos);
  // the embedded text is the same JSON document
  auto back = io::parse_animation_json(with.substr(at + open_tag.size(), end - at - open_tag.size()), "page");
  REQUIRE(back);
  CHECK(back->agents[0].name == "x</script><b>");
  CHECK(back->frame_count == 12);
  const fs::path d = fresh_dir("viewer");
  a.audio.clear();
  for (auto& t : a.agents) t.audio.clear();
  REQUIRE(io::write_viewer_html((d / "viewer.html").string(), page, &a));
  CHECK(slurp(d / "viewer.html") == io::viewer_page_with_json(page, *io::encode_json(a)));
  CHECK(temp_files_in(d) == 0);
  fs::remove_all(d);
}
