// SPDX-License-Identifier: MIT
// The pipeline's rhythm slot (pipeline::net_rhythm<models::rhythm_v1>, pipeline/rhythm_slot.hpp):
// its defaults are the committed calibration (models/data/rhythm_slot_fit.json), its output is
// deterministic for a seed, independent of how far ahead the caller pushes, causal within
// k_lookahead_frames and allocation-free; the speech-event layer adds a zero-mean pitch residual.
// Its realism (docs/calibration.md §5 on an unseen dialogue) is checked in test_realism.cpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <s3gaze/audio/features.hpp>
#include <s3gaze/models/rhythm_v1.hpp>
#include <s3gaze/training/head_teacher.hpp>
#include <s3gaze/pipeline/rhythm_slot.hpp>

#include "support/alloc_counter.hpp"

using namespace s3gaze;
using slot_t = pipeline::net_rhythm<models::rhythm_v1>;

namespace {

struct interval {
  double start_s, end_s;
};

// Synthetic feature frames: motion::make_synthetic_prosody (syllables, accents) for energy,
// f0, voicing and speech, and mel energies that follow the energy with a fixed spectral tilt.
std::vector<audio::feature_frame> synthetic_frames(double seconds, std::uint64_t seed) {
  std::vector<interval> own, partner;
  for (double t = 0.5; t + 3.0 < seconds; t += 6.0) {
    own.push_back({t, t + 2.6});
    partner.push_back({t + 3.1, t + 5.6});
  }
  const std::size_t n = static_cast<std::size_t>(seconds * 100.0);
  std::vector<motion::prosody_frame> pr(n);
  motion::make_synthetic_prosody(span<const interval>(own.data(), own.size()),
                                 span<const interval>(partner.data(), partner.size()), 100.0, seed,
                                 span<motion::prosody_frame>(pr));
  std::vector<audio::feature_frame> ff(n);
  for (std::size_t k = 0; k < n; ++k) {
    audio::feature_frame& f = ff[k];
    f = audio::feature_frame{};
    f.energy_db = pr[k].energy_db;
    f.f0_hz = pr[k].f0_hz;
    f.voiced = pr[k].voiced;
    f.speech = pr[k].speaking;
    for (int i = 0; i < 64; ++i) f.mel[i] = 0.23f * pr[k].energy_db - 0.05f * static_cast<float>(i);
    f.index = static_cast<std::int64_t>(k);
  }
  return ff;
}

// One step of the slot for frame f, its offset written to out[0..3) (pitch, yaw, roll).
void step_into(slot_t& s, const audio::feature_frame& f, float* out) noexcept {
  ik::head_anglesf o;
  s.step(f, o);
  out[0] = o.pitch;
  out[1] = o.yaw;
  out[2] = o.roll;
}

// The slot over ff with the caller pushing `lead` frames ahead (>= k_lookahead_frames); the
// tail is padded with the last frame, as tests/models/test_realism.cpp drains it.
std::vector<float> run(slot_t& s, const std::vector<audio::feature_frame>& ff, std::size_t lead) {
  std::vector<float> out(3 * ff.size());
  for (std::size_t k = 0; k < ff.size() + lead; ++k) {
    s.push_ahead(k < ff.size() ? ff[k] : ff.back());
    if (k >= lead) {
      const std::size_t t = k - lead;
      step_into(s, ff[t], out.data() + 3 * t);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("rhythm slot: the defaults are the calibration in models/data/rhythm_slot_fit.json", "[models][rhythm_slot]") {
  std::ifstream in(std::string(S3GAZE_SOURCE_DIR) + "/models/data/rhythm_slot_fit.json");
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(ss.str(), nullptr, false);
  REQUIRE(!j.is_discarded());
  REQUIRE(j.contains("fitted"));
  const nlohmann::json& f = j["fitted"];
  REQUIRE(f.size() >= 10);
  // The header carries the JSON's numbers (4 decimals) verbatim: equal up to double rounding.
  const double tol = 1e-12;
  const motion::drift_params d = pipeline::rhythm_slot_drift();
  const pipeline::rhythm_event_params e = pipeline::rhythm_slot_events();
  const char* axes[3] = {"pitch", "yaw", "roll"};
  const char* c[3] = {"p", "y", "r"};
  for (int a = 0; a < 3; ++a) {
    CHECK(std::abs(f.at(std::string("gain_") + axes[a]).get<double>() - pipeline::k_rhythm_slot_gain[a]) < tol);
    // The fitted gain = the variance-matched gain x the fitted factor (rounded to 4 decimals).
    CHECK(std::abs(j["gain"][a]["gain"].get<double>() * j.at("gain_scale_fitted").at(a).get<double>() -
                   pipeline::k_rhythm_slot_gain[a]) < 1e-4);
    CHECK(std::abs(f.at(std::string("drift_sd_speaking_") + c[a]).get<double>() - d.drift_sd_speaking_deg[a]) < tol);
    CHECK(std::abs(f.at(std::string("drift_sd_listening_") + c[a]).get<double>() - d.drift_sd_listening_deg[a]) < tol);
    CHECK(std::abs(f.at(std::string("ev_nod_") + c[a]).get<double>() - e.nod_axis_sd[a]) < tol);
    CHECK(std::abs(f.at(std::string("ev_pf_") + c[a]).get<double>() - e.phrase_final_axis_sd[a]) < tol);
  }
  CHECK(std::abs(f.at("drift_tau_s").get<double>() - d.drift_tau_s) < tol);
  CHECK(std::abs(f.at("ev_nod_amp_deg").get<double>() - e.nod_amp_deg) < tol);
  // The slot applies them.
  auto s = std::make_unique<slot_t>();
  for (int a = 0; a < 3; ++a) CHECK(s->head().params.output_scale[a] == pipeline::k_rhythm_slot_gain[a]);
  CHECK(s->drift.drift_tau_s == d.drift_tau_s);
  CHECK(s->events.nod_axis_sd[1] == e.nod_axis_sd[1]);
  // The fit's own record: the real slot gave exactly the evaluator's statistics.
  CHECK(j.at("real_slot_equals_evaluator").get<bool>());
}

TEST_CASE("rhythm slot: deterministic for a seed, independent of the push-ahead lead, no allocation",
          "[models][rhythm_slot]") {
  const std::vector<audio::feature_frame> ff = synthetic_frames(60.0, 3);
  REQUIRE(ff.size() == 6000);
  auto a = std::make_unique<slot_t>();
  auto b = std::make_unique<slot_t>();
  static_assert(noexcept(a->push_ahead(ff[0])), "push_ahead is noexcept");
  static_assert(noexcept(a->step(ff[0], std::declval<ik::head_anglesf&>())), "step is noexcept");
  static_assert(noexcept(a->reset(1)), "reset is noexcept");
  a->reset(5);
  b->reset(5);
  std::vector<float> oa(3 * ff.size()), ob;
  {
    s3gaze_test::alloc_guard g;
    const std::size_t lead = slot_t::k_lookahead_frames;
    for (std::size_t k = 0; k < ff.size() + lead; ++k) {
      a->push_ahead(k < ff.size() ? ff[k] : ff.back());
      if (k >= lead) step_into(*a, ff[k - lead], oa.data() + 3 * (k - lead));
    }
    CHECK(g.count() == 0);
  }
  // The pipeline pushes ahead by its turn lookahead (up to k_queue_frames), not 16.
  ob = run(*b, ff, 100);
  REQUIRE(oa.size() == ob.size());
  CHECK(std::memcmp(oa.data(), ob.data(), oa.size() * sizeof(float)) == 0);
  // Same seed after a reset: the same bits; another seed: another head.
  a->reset(5);
  const std::vector<float> oc = run(*a, ff, slot_t::k_lookahead_frames);
  CHECK(std::memcmp(oa.data(), oc.data(), oa.size() * sizeof(float)) == 0);
  a->reset(6);
  const std::vector<float> od = run(*a, ff, slot_t::k_lookahead_frames);
  CHECK(std::memcmp(oa.data(), od.data(), oa.size() * sizeof(float)) != 0);
  // It moves: non-zero spread on every axis (the network and the seeded layers).
  for (int ax = 0; ax < 3; ++ax) {
    double s = 0, s2 = 0;
    for (std::size_t t = 0; t < ff.size(); ++t) {
      s += oa[3 * t + ax];
      s2 += static_cast<double>(oa[3 * t + ax]) * oa[3 * t + ax];
    }
    const double sd = std::sqrt(s2 / ff.size() - (s / ff.size()) * (s / ff.size()));
    CHECK(rad2deg(sd) > 0.3);
  }
}

TEST_CASE("rhythm slot: the output of frame t uses audio up to t + k_lookahead_frames only", "[models][rhythm_slot]") {
  std::vector<audio::feature_frame> x = synthetic_frames(40.0, 11);
  std::vector<audio::feature_frame> y = synthetic_frames(40.0, 12);  // other speech
  const std::size_t T = 2000, L = slot_t::k_lookahead_frames;
  for (std::size_t k = 0; k <= T + L; ++k) y[k] = x[k];  // identical up to frame T + L
  auto s = std::make_unique<slot_t>();
  s->reset(9);
  const std::vector<float> ox = run(*s, x, 64);
  s->reset(9);
  const std::vector<float> oy = run(*s, y, 64);
  CHECK(std::memcmp(ox.data(), oy.data(), 3 * (T + 1) * sizeof(float)) == 0);
  bool differs_later = false;
  for (std::size_t i = 3 * (T + 1); i < ox.size(); ++i) differs_later = differs_later || ox[i] != oy[i];
  CHECK(differs_later);  // the later audio does matter
}

TEST_CASE("rhythm slot: drift_enabled = false is the network alone, with the fitted gain, leading by k_lead_frames",
          "[models][rhythm_slot]") {
  const std::vector<audio::feature_frame> ff = synthetic_frames(20.0, 4);
  auto s = std::make_unique<slot_t>();
  s->drift_enabled = false;
  s->reset(1);
  const std::vector<float> o = run(*s, ff, slot_t::k_lookahead_frames);
  auto h = std::make_unique<motion::rhythmic_head<slot_t::model_type>>();
  h->net().bind<models::rhythm_v1>();
  for (int a = 0; a < 3; ++a) h->params.output_scale[a] = pipeline::k_rhythm_slot_gain[a];
  h->reset();
  static_assert(slot_t::k_lookahead_frames == slot_t::head_type::k_latency_frames + slot_t::k_lead_frames,
                "the slot's lookahead is the network's latency plus the head lead");
  static_assert(slot_t::k_lead_frames == pipeline::k_rhythm_head_lead_frames, "the documented lead");
  // The network's output of frame j is the slot's output at frame j - k_lead_frames.
  std::size_t j = 0, compared = 0, mismatches = 0;
  for (std::size_t k = 0; k < ff.size() + slot_t::k_lookahead_frames; ++k) {
    ik::head_angles a;
    if (!h->push_frame(k < ff.size() ? ff[k] : ff.back(), motion::transcript_cues{}, a)) continue;
    if (j >= slot_t::k_lead_frames && j - slot_t::k_lead_frames < ff.size()) {
      const std::size_t t = j - slot_t::k_lead_frames;
      mismatches += o[3 * t] != static_cast<float>(a.pitch) || o[3 * t + 1] != static_cast<float>(a.yaw) ||
                    o[3 * t + 2] != static_cast<float>(a.roll);
      ++compared;
    }
    ++j;
  }
  CHECK(compared == ff.size());
  CHECK(mismatches == 0);
}

TEST_CASE("rhythm events: a zero-mean pitch residual, nothing without own speech", "[models][rhythm_slot]") {
  const std::vector<audio::feature_frame> ff = synthetic_frames(600.0, 21);
  pipeline::rhythm_events ev;
  ev.reset(pipeline::rhythm_slot_events(), 100.0, 16, 1234);
  std::vector<ik::head_anglesf> o;
  std::size_t speech_frames = 0;
  for (const audio::feature_frame& f : ff) {
    motion::prosody_frame p;
    p.energy_db = f.energy_db;
    p.f0_hz = f.f0_hz;
    p.voiced = f.voiced;
    p.speaking = f.speech;
    speech_frames += f.speech;
    ik::head_anglesf h;
    if (ev.push(p, h)) o.push_back(h);
  }
  REQUIRE(o.size() == ff.size() - 16);
  REQUIRE(speech_frames > 20000);
  double m[3] = {0, 0, 0}, m2[3] = {0, 0, 0};
  for (const ik::head_anglesf& h : o) {
    const double v[3] = {h.pitch, h.yaw, h.roll};
    for (int a = 0; a < 3; ++a) {
      m[a] += v[a] / o.size();
      m2[a] += v[a] * v[a] / o.size();
    }
  }
  for (int a = 0; a < 3; ++a) {
    const double sd = std::sqrt(m2[a] - m[a] * m[a]);
    INFO("axis " << a << ": mean " << rad2deg(m[a]) << " deg, sd " << rad2deg(sd) << " deg");
    CHECK(rad2deg(sd) > 0.2);  // it moves: pitch 0.27 deg at the fitted 0.5 deg peak size, yaw / roll more
    // ~1000 independent zero-mean movements in 10 minutes: the mean's standard error is about
    // sd / 30, so 0.15 sd is 4-5 standard errors (the stream is deterministic: no flakiness).
    CHECK(std::abs(m[a]) < 0.15 * sd);
  }
  // Silence only (the listener side): no cue, no movement.
  ev.reset(pipeline::rhythm_slot_events(), 100.0, 16, 1234);
  std::size_t moving = 0;
  for (int k = 0; k < 3000; ++k) {
    motion::prosody_frame p;
    p.energy_db = -60.f + 10.f * static_cast<float>(std::sin(k * 0.3));
    ik::head_anglesf h;
    if (ev.push(p, h)) moving += h.pitch != 0.f || h.yaw != 0.f || h.roll != 0.f;
  }
  CHECK(moving == 0);
}
