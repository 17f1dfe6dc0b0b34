// SPDX-License-Identifier: MIT
// io/net_weights.hpp: loading net weights at run time from a PyTorch state_dict saved as JSON.
//
//   using M = net::model<float, 65, 1, net::lstm<65, 64>, net::dense<64, 1, net::sigmoid>>;
//   std::vector<float> buf(M::weight_buffer_floats());          // caller-owned
//   auto t = io::load_net_weights<M>("w.json", buf, "lstm:lstm(65,64) | dense:dense(64,1,sigmoid)");
//   if (!t) { print(t.err().message()); }  M m; m.bind(*t);
//
// The JSON is what models/tools/export_weights.py reads: {"state_dict": {key: nested lists},
// optional "arch": "...", optional "input_mean"/"input_std": [In]} or a bare state_dict object.
// `arch` (same syntax as the generator's --arch; empty = the file's "arch" field) names the key
// prefix of every layer; it must describe the same layers as the model type (kinds, widths,
// attention window/heads, dense activation), otherwise an error names the layer. Tensors are
// packed into `buffer` in exactly the kernel layout the generated headers contain (tests check
// both paths give identical outputs), converted to the model's storage type. The returned table
// points into `buffer`, which must outlive the model's use of it.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../core/span.hpp"
#include "../net/model.hpp"
#include "error.hpp"
#include "file.hpp"

namespace s3gaze::io {

namespace detail {

struct arch_layer {
  std::string prefix, kind, text;
  std::vector<std::string> pos;
  std::map<std::string, std::string> kw;
};

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\n");
  return s.substr(b, e - b + 1);
}

inline bool parse_arch(const std::string& arch, std::vector<arch_layer>& out, std::string& err) {
  std::string s = arch;
  for (std::size_t p; (p = s.find("->")) != std::string::npos;) s.replace(p, 2, "|");
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t bar = s.find('|', start);
    if (bar == std::string::npos) bar = s.size();
    const std::string part = trim(s.substr(start, bar - start));
    start = bar + 1;
    if (part.empty()) continue;
    arch_layer L;
    L.text = part;
    const auto lp = part.find('('), rp = part.rfind(')');
    if (lp == std::string::npos || rp == std::string::npos || rp < lp || rp + 1 != part.size()) {
      err = "cannot parse layer '" + part + "' (expected [PREFIX:]TYPE(ARGS))";
      return false;
    }
    std::string head = trim(part.substr(0, lp));
    const auto colon = head.find(':');
    if (colon != std::string::npos) {
      L.prefix = trim(head.substr(0, colon));
      head = trim(head.substr(colon + 1));
    }
    L.kind = head;
    for (auto& c : L.kind) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    std::string args = part.substr(lp + 1, rp - lp - 1);
    std::size_t a0 = 0;
    while (a0 <= args.size()) {
      std::size_t comma = args.find(',', a0);
      if (comma == std::string::npos) comma = args.size();
      const std::string arg = trim(args.substr(a0, comma - a0));
      a0 = comma + 1;
      if (arg.empty()) continue;
      const auto eq = arg.find('=');
      if (eq == std::string::npos) {
        L.pos.push_back(arg);
      } else {
        L.kw[trim(arg.substr(0, eq))] = trim(arg.substr(eq + 1));
      }
    }
    out.push_back(std::move(L));
  }
  if (out.empty()) {
    err = "empty arch string";
    return false;
  }
  return true;
}

inline bool to_size(const std::string& s, std::size_t& v) {
  if (s.empty()) return false;
  v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::size_t>(c - '0');
  }
  return true;
}

inline const char* kind_name(net::layer_kind k) {
  switch (k) {
    case net::layer_kind::dense: return "dense";
    case net::layer_kind::lstm: return "lstm";
    case net::layer_kind::gru: return "gru";
    case net::layer_kind::bilstm: return "bilstm";
    case net::layer_kind::bigru: return "bigru";
    case net::layer_kind::attention: return "attention";
  }
  return "?";
}
inline const char* act_name(net::activation_kind a) {
  switch (a) {
    case net::activation_kind::identity: return "identity";
    case net::activation_kind::relu: return "relu";
    case net::activation_kind::sigmoid: return "sigmoid";
    case net::activation_kind::tanh: return "tanh";
  }
  return "?";
}

/// Compares one arch layer with the model's layer; returns an empty string when they agree.
inline std::string check_layer(const arch_layer& L, const net::layer_info& info) {
  const std::string want = kind_name(info.kind);
  if (L.kind != want) return "arch layer '" + L.text + "' is " + L.kind + ", the model has " + want;
  std::size_t a = 0, b = 0;
  if (L.pos.size() < 2 || !to_size(L.pos[0], a) || !to_size(L.pos[1], b))
    return "arch layer '" + L.text + "' needs two sizes";
  if (info.kind == net::layer_kind::dense) {
    if (a != info.in || b != info.out) goto sizes;
    const std::string act = L.pos.size() > 2 ? L.pos[2] : (L.kw.count("act") ? L.kw.at("act") : "identity");
    if (act != act_name(info.activation))
      return "arch layer '" + L.text + "' has activation " + act + ", the model " + act_name(info.activation);
  } else if (info.kind == net::layer_kind::attention) {
    std::size_t heads = 1;
    if (L.kw.count("heads") && !to_size(L.kw.at("heads"), heads)) return "bad heads in '" + L.text + "'";
    if (a != info.in || b != info.window || heads != info.heads) goto sizes;
  } else {
    if (a != info.in || b != info.hidden) goto sizes;
  }
  return "";
sizes:
  return "arch layer '" + L.text + "' does not match the model's layer sizes (in " +
         std::to_string(info.in) + ", out " + std::to_string(info.out) + ")";
}

struct packer {
  const nlohmann::json* sd;
  std::string file;
  std::string where_prefix;

  // Reads a float matrix [rows][cols] (or a vector when cols == 0) into row-major `out`.
  result<std::vector<float>> get(const std::string& key, std::size_t rows, std::size_t cols) const {
    const std::string where = where_prefix + "/" + key;
    auto it = sd->find(key);
    if (it == sd->end()) return make_error(file, where, "missing state_dict key '" + key + "'");
    const nlohmann::json& j = *it;
    std::vector<float> v;
    if (!j.is_array() || j.size() != rows)
      return make_error(file, where, "expected " + std::to_string(rows) + " rows");
    v.reserve(rows * (cols ? cols : 1));
    for (std::size_t r = 0; r < rows; ++r) {
      if (cols == 0) {
        if (!j[r].is_number()) return make_error(file, where + "/" + std::to_string(r), "not a number");
        v.push_back(j[r].get<float>());
        continue;
      }
      if (!j[r].is_array() || j[r].size() != cols)
        return make_error(file, where + "/" + std::to_string(r), "expected " + std::to_string(cols) + " columns");
      for (std::size_t c = 0; c < cols; ++c) {
        if (!j[r][c].is_number())
          return make_error(file, where + "/" + std::to_string(r) + "/" + std::to_string(c), "not a number");
        v.push_back(j[r][c].get<float>());
      }
    }
    return v;
  }
};

// torch [gates*h][n] -> [n][gates][pad(h)]
inline std::vector<float> colmajor(const std::vector<float>& w, std::size_t gates, std::size_t h,
                                   std::size_t n) {
  const std::size_t hp = net::pad_to(h);
  std::vector<float> out(n * gates * hp, 0.0f);
  for (std::size_t g = 0; g < gates; ++g)
    for (std::size_t r = 0; r < h; ++r)
      for (std::size_t j = 0; j < n; ++j) out[(j * gates + g) * hp + r] = w[(g * h + r) * n + j];
  return out;
}
inline std::vector<float> gatevec(const std::vector<float>& b, std::size_t gates, std::size_t h) {
  const std::size_t hp = net::pad_to(h);
  std::vector<float> out(gates * hp, 0.0f);
  for (std::size_t g = 0; g < gates; ++g)
    for (std::size_t r = 0; r < h; ++r) out[g * hp + r] = b[g * h + r];
  return out;
}

inline std::string key_of(const arch_layer& L, const std::string& name) {
  return L.prefix.empty() ? name : L.prefix + "." + name;
}

// Packs one layer into tensors (float, kernel layout).
inline result<std::vector<std::vector<float>>> pack_layer(const packer& p, const arch_layer& L,
                                                          const net::layer_info& info) {
  using K = net::layer_kind;
  std::vector<std::vector<float>> t;
  std::size_t l = 0;
  if (L.kw.count("l") && !to_size(L.kw.at("l"), l))
    return make_error(p.file, "", "bad layer index in '" + L.text + "'");
  auto rnn = [&](const std::string& suffix, std::size_t gates) -> result<void> {
    const std::size_t h = info.hidden, n = info.in;
    const std::string ls = "_l" + std::to_string(l) + suffix;
    auto wih = p.get(key_of(L, "weight_ih" + ls), gates * h, n);
    if (!wih) return wih.err();
    auto whh = p.get(key_of(L, "weight_hh" + ls), gates * h, h);
    if (!whh) return whh.err();
    auto bih = p.get(key_of(L, "bias_ih" + ls), gates * h, 0);
    if (!bih) return bih.err();
    auto bhh = p.get(key_of(L, "bias_hh" + ls), gates * h, 0);
    if (!bhh) return bhh.err();
    t.push_back(colmajor(*wih, gates, h, n));
    t.push_back(colmajor(*whh, gates, h, h));
    if (gates == 4) {
      std::vector<float> b(4 * h);
      for (std::size_t i = 0; i < 4 * h; ++i) b[i] = (*bih)[i] + (*bhh)[i];
      t.push_back(gatevec(b, 4, h));
    } else {
      std::vector<float> bx(3 * h), bhn(h);
      for (std::size_t i = 0; i < 2 * h; ++i) bx[i] = (*bih)[i] + (*bhh)[i];
      for (std::size_t i = 2 * h; i < 3 * h; ++i) bx[i] = (*bih)[i];
      for (std::size_t i = 0; i < h; ++i) bhn[i] = (*bhh)[2 * h + i];
      t.push_back(gatevec(bx, 3, h));
      t.push_back(gatevec(bhn, 1, h));
    }
    return {};
  };
  if (info.kind == K::lstm || info.kind == K::gru || info.kind == K::bilstm || info.kind == K::bigru) {
    const std::size_t gates = (info.kind == K::lstm || info.kind == K::bilstm) ? 4 : 3;
    auto r = rnn("", gates);
    if (!r) return r.err();
    if (info.kind == K::bilstm || info.kind == K::bigru) {
      auto r2 = rnn("_reverse", gates);
      if (!r2) return r2.err();
    }
  } else if (info.kind == K::dense) {
    auto w = p.get(key_of(L, "weight"), info.out, info.in);
    if (!w) return w.err();
    auto b = p.get(key_of(L, "bias"), info.out, 0);
    if (!b) return b.err();
    t.push_back(colmajor(*w, 1, info.out, info.in));
    t.push_back(gatevec(*b, 1, info.out));
  } else {
    const std::size_t d = info.in;
    auto w = p.get(key_of(L, "in_proj_weight"), 3 * d, d);
    if (!w) return w.err();
    auto b = p.get(key_of(L, "in_proj_bias"), 3 * d, 0);
    if (!b) return b.err();
    auto wo = p.get(key_of(L, "out_proj.weight"), d, d);
    if (!wo) return wo.err();
    auto bo = p.get(key_of(L, "out_proj.bias"), d, 0);
    if (!bo) return bo.err();
    t.push_back(colmajor(*w, 3, d, d));
    t.push_back(gatevec(*b, 3, d));
    t.push_back(colmajor(*wo, 1, d, d));
    t.push_back(gatevec(*bo, 1, d));
  }
  return t;
}

}  // namespace detail

/// Packs weights from JSON text (see the header comment); `file` names the source in errors.
template <class Model>
result<net::weight_table> parse_net_weights(const std::string& text, const std::string& file,
                                            span<float> buffer, const std::string& arch = "") {
  using storage = typename Model::storage;
  using wtype = typename storage::type;
  static_assert(Model::k_tensors <= net::weight_table::k_max_tensors, "too many tensors");
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return make_error(file, "", "not a JSON object");
  const bool wrapped = doc.contains("state_dict");
  const nlohmann::json& sd = wrapped ? doc["state_dict"] : doc;
  if (!sd.is_object()) return make_error(file, "/state_dict", "not an object");
  std::string a = arch;
  if (a.empty()) {
    if (!doc.contains("arch") || !doc["arch"].is_string())
      return make_error(file, "/arch", "no arch string given and none in the file");
    a = doc["arch"].get<std::string>();
  }
  std::vector<detail::arch_layer> layers;
  std::string err;
  if (!detail::parse_arch(a, layers, err)) return make_error(file, "arch", err);
  if (layers.size() != Model::k_layers)
    return make_error(file, "arch", "arch has " + std::to_string(layers.size()) +
                                        " layers, the model " + std::to_string(Model::k_layers));
  if (buffer.size() < Model::weight_buffer_floats())
    return make_error(file, "", "weight buffer too small: need " +
                                    std::to_string(Model::weight_buffer_floats()) + " floats");
  detail::packer p{&sd, file, wrapped ? "/state_dict" : ""};
  std::vector<std::vector<float>> tensors;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const net::layer_info info = Model::layer(i);
    const std::string why = detail::check_layer(layers[i], info);
    if (!why.empty()) return make_error(file, "arch layer " + std::to_string(i), why);
    auto t = detail::pack_layer(p, layers[i], info);
    if (!t) return t.err();
    for (auto& v : *t) tensors.push_back(std::move(v));
  }
  if (tensors.size() != Model::k_tensors) return make_error(file, "", "internal: tensor count");

  // Lay the tensors out in the buffer, each 64-byte aligned.
  float* base = buffer.data();
  while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
  float* cur = base;
  net::weight_table table;
  table.count = Model::k_tensors;
  table.storage = storage::k_kind;
  for (std::size_t i = 0; i < tensors.size(); ++i) {
    const auto& v = tensors[i];
    if (v.size() != Model::tensor_size(i)) return make_error(file, "", "internal: tensor size");
    table.tensors[i] = cur;
    table.sizes[i] = v.size();
    if (Model::tensor_is_matrix(i) && sizeof(wtype) == 2) {
      std::vector<std::uint16_t> bits(v.size());
      for (std::size_t k = 0; k < v.size(); ++k) bits[k] = static_cast<std::uint16_t>(net::narrow<storage>(v[k]));
      std::memcpy(cur, bits.data(), bits.size() * 2);
      cur += net::pad_to((v.size() + 1) / 2);
    } else {
      std::memcpy(cur, v.data(), v.size() * sizeof(float));
      cur += net::pad_to(v.size());
    }
  }
  if (doc.contains("input_mean") || doc.contains("input_std")) {
    const std::size_t n = Model::k_in;
    for (const char* k : {"input_mean", "input_std"}) {
      if (!doc.contains(k) || !doc[k].is_array() || doc[k].size() != n)
        return make_error(file, std::string("/") + k, "expected an array of " + std::to_string(n) + " numbers");
      for (std::size_t i = 0; i < n; ++i) {
        if (!doc[k][i].is_number()) return make_error(file, std::string("/") + k + "/" + std::to_string(i), "not a number");
        cur[i] = doc[k][i].get<float>();
        if (k[6] == 's' && !(cur[i] > 0.0f))
          return make_error(file, std::string("/") + k + "/" + std::to_string(i), "must be positive");
      }
      if (k[6] == 'm') table.input_mean = cur; else table.input_std = cur;
      cur += net::pad_to(n);
    }
    table.input_size = n;
  }
  return table;
}

/// Reads `path` and packs it (see parse_net_weights).
template <class Model>
result<net::weight_table> load_net_weights(const std::string& path, span<float> buffer,
                                           const std::string& arch = "") {
  auto text = read_file(path);
  if (!text) return text.err();
  return parse_net_weights<Model>(*text, path, buffer, arch);
}

}  // namespace s3gaze::io
