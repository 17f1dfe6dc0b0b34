// SPDX-License-Identifier: MIT
// Planner behaviour on constructed inputs: state machine, features, overrides, scene
// capture, mutual gaze, N-party partners, walk statistics, determinism, allocation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "s3gaze/audio/features.hpp"
#include "s3gaze/gaze/gaze.hpp"
#include "support/alloc_counter.hpp"

using namespace s3gaze;
using namespace s3gaze::gaze;

namespace {

// A rule-based aversion policy for planner tests (not shipped): the aversion model of Andrist
// et al. written as a probability, reading only the turn-timing inputs [130..133]:
//   * cognitive aversion: while speaking and less than cognitive_s (1.2 s) into the turn,
//     p = p_high (0.8); floor management: while speaking and less than floor_s (2.3 s) before
//     the sentence ends (and at least half of cognitive_s into it), p = p_low (0.15);
//   * otherwise p_low, except during intimacy aversions: focus gaps log-normal (mu 0.731,
//     sigma 1.09 ln s), aversion bouts log-normal (mu 0.04, sigma 0.955), both clamped to
//     [0.17, 12] s and drawn from the reset seed; there p = p_high.
class placeholder_aversion_policy {
 public:
  double cognitive_s = 1.2;
  double floor_s = 2.3;
  float p_high = 0.8f;
  float p_low = 0.15f;
  double focus_mu = 0.731, focus_sigma = 1.09;      ///< focus gaps, log-normal (ln s)
  double speaking_gap_scale = 1.0;                   ///< < 1: speakers avert more often
  double aversion_mu = 0.04, aversion_sigma = 0.955; ///< aversion bouts, log-normal (ln s)

  void reset(std::uint64_t seed) noexcept {
    m_rng.reseed(seed);
    m_frame = 0;
    m_next_start = -1.0;
    m_end = -1.0;
  }

  float operator()(const float* f) noexcept {
    const double t = static_cast<double>(m_frame++) / k_feature_rate_hz;
    const bool own = f[aversion_feature::k_own_speaking] > 0.5f;
    const double elapsed = f[aversion_feature::k_turn_elapsed];
    const double remaining = f[aversion_feature::k_sentence_remaining];
    if (m_next_start < 0.0) schedule(t, own);
    if (t >= m_end) schedule(t, own);  // the last intimacy aversion is over: plan the next
    if (own && remaining > 0.0 && remaining <= floor_s && elapsed >= 0.5 * cognitive_s)
      return p_low;
    if (own && elapsed < cognitive_s) return p_high;
    return (t >= m_next_start && t < m_end) ? p_high : p_low;
  }

 private:
  void schedule(double t, bool speaking) noexcept {
    const double gap = clamp(m_rng.lognormal(focus_mu, focus_sigma) * (speaking ? speaking_gap_scale : 1.0),
                             0.17, 12.0);
    const double dur = clamp(m_rng.lognormal(aversion_mu, aversion_sigma), 0.17, 12.0);
    m_next_start = t + gap;
    m_end = m_next_start + dur;
  }

  rng m_rng{0};
  std::int64_t m_frame = 0;
  double m_next_start = -1.0, m_end = -1.0;
};


using plan_t = planner<>;
using scene_t = plan_t::scene_type;

scene_t dyad() {
  scene_t sc;
  agent a;
  a.name = "A";
  a.position = vec3(0.0f, 1.6f, 0.0f);
  a.facing = vec3(0, 0, 1);
  sc.agents.push_back(a);
  a.name = "B";
  a.position = vec3(0.0f, 1.6f, 1.2f);
  a.facing = vec3(0, 0, -1);
  sc.agents.push_back(a);
  return sc;
}

void add_static(scene_t& sc, const char* name, vec3 p, float s) {
  scene_t::hotspot_type h;
  h.name = name;
  h.keys.push_back({0.0, p, s});
  sc.hotspots.push_back(h);
}

tag_span tag(tag_kind k, int agent, double t0, double t1, int hotspot = -1, int target_agent = -1) {
  tag_span s;
  s.kind = k;
  s.agent = agent;
  s.start_s = t0;
  s.end_s = t1;
  s.target_hotspot = hotspot;
  s.target_agent = target_agent;
  return s;
}

// p alternating 0.9 / 0.1 with the given half period (s): a clear aversion rhythm.
float square(double t, double half) { return (static_cast<long>(t / half) % 2) ? 0.1f : 0.9f; }

struct run_result {
  std::vector<plan_t::output> frames;
};

template <class InputFn>
run_result run(plan_t& p, std::size_t n, InputFn&& fn) {
  run_result r;
  r.frames.reserve(n);
  plan_t::input in;
  plan_t::output o;
  for (std::size_t i = 0; i < n; ++i) {
    in = plan_t::input{};
    fn(static_cast<double>(i) / 100.0, in);
    REQUIRE(p.step(in, o) == status::ok);
    r.frames.push_back(o);
  }
  return r;
}

}  // namespace

TEST_CASE("state machine: thresholds and what delta-p is measured against", "[gaze][state]") {
  s3_state_machine sm;
  sm.reset();
  // start: focused with trough 0 -> rising to 0.45 stays focused (p < 0.5)
  for (float p : {0.1f, 0.3f, 0.45f}) REQUIRE_FALSE(sm.step(p));
  REQUIRE(sm.step(0.6f));  // rise of 0.5 above the trough 0.1... and p > 0.5
  // averted: the peak is tracked; a fall to 0.55 is not enough (p > 0.5)
  REQUIRE(sm.step(0.9f));
  REQUIRE(sm.step(0.55f));
  REQUIRE_FALSE(sm.step(0.45f));  // 0.45 below the peak 0.9 and < 0.5
  // hysteresis: entered focus at 0.45; a rise to 0.6 is only 0.15 -> still focused
  REQUIRE_FALSE(sm.step(0.6f));
  REQUIRE_FALSE(sm.step(0.64f));
  REQUIRE(sm.step(0.66f));  // 0.21 above the trough 0.45
  // forced states restart the extreme at the current p
  sm.force(false, 0.9f);
  REQUIRE_FALSE(sm.step(0.9f));
  REQUIRE_FALSE(sm.step(0.95f));
}

namespace {
struct test_hold_fit {  // log seconds: median holds 1.0 s focus, 0.5 s averted
  static constexpr double k_focus_hold_mu = 0.0, k_focus_hold_sigma = 0.8, k_focus_hold_max_s = 60.0;
  static constexpr double k_averted_hold_mu = -0.6931471805599453, k_averted_hold_sigma = 0.6, k_averted_hold_max_s = 3.0;
  static constexpr double k_cue_fraction = 0.5, k_moved_delta = 0.01;
};
}  // namespace

TEST_CASE("hold state machine: log-normal holds, cut, seeded", "[gaze][state]") {
  // p asks for the other state only mildly (0.40 / 0.46 while focused, 0.55 while averted: it
  // moves towards the other state but gives no S3 swing across 0.5), so every bout lasts exactly its
  // drawn hold (at least one frame): the bouts' log-durations have the fit's mean and sd, and
  // no aversion lasts longer than its cut (3 s).
  hold_state_machine<test_hold_fit> m;
  m.seed(99);
  std::vector<double> lf, la;
  bool s = false;
  int len = 0, longest_aversion = 0;
  for (int k = 0; k < 2000000 && la.size() < 4000; ++k) {
    const bool v = m.step(s ? 0.55f : (k % 2 ? 0.40f : 0.46f));
    ++len;
    if (v != s) {
      if (k > len) (s ? la : lf).push_back(std::log(len / 100.0));
      if (s) longest_aversion = std::max(longest_aversion, len);
      s = v;
      len = 0;
    }
  }
  REQUIRE(la.size() == 4000);
  CHECK(longest_aversion <= 300);
  auto mean_sd = [](const std::vector<double>& v, double& mean, double& sd) {
    mean = 0;
    for (double x : v) mean += x;
    mean /= v.size();
    sd = 0;
    for (double x : v) sd += (x - mean) * (x - mean);
    sd = std::sqrt(sd / (v.size() - 1));
  };
  double mf, sf, ma, sa;
  mean_sd(lf, mf, sf);
  mean_sd(la, ma, sa);
  CHECK(std::abs(mf - test_hold_fit::k_focus_hold_mu) < 0.05);
  CHECK(std::abs(sf - test_hold_fit::k_focus_hold_sigma) < 0.05);
  // the aversions' log-durations: the log-normal cut at log 3 s (0.14 % of the draws)
  CHECK(std::abs(ma - test_hold_fit::k_averted_hold_mu) < 0.05);
  CHECK(std::abs(sa - test_hold_fit::k_averted_hold_sigma) < 0.05);
  // The same seed gives the same states; reset() restarts the seeded stream.
  hold_state_machine<test_hold_fit> a, b;
  a.seed(5);
  b.seed(5);
  const int hold = a.hold_left();
  REQUIRE(hold > 1);
  rng r(3);
  for (int k = 0; k < 20000; ++k) {
    const float x = static_cast<float>(r.uniform());
    REQUIRE(a.step(x) == b.step(x));
  }
  a.reset();
  REQUIRE(a.hold_left() == hold);
}

TEST_CASE("hold state machine: the network's cues end a state only after cue_fraction of its hold, the hold ends it",
          "[gaze][state]") {
  hold_state_machine<test_hold_fit> a;
  int seed = 1;
  for (;; ++seed) {  // a first focus hold of at least 1 s
    a.seed(static_cast<std::uint64_t>(seed));
    if (a.hold_left() >= 100) break;
  }
  const int hold = a.hold_drawn();
  REQUIRE(a.hold_left() == hold);
  const int first = (hold + 1) / 2;  // the first frame with elapsed >= cue_fraction * hold
  // A clear S3 swing (0.1 -> 0.9) before half of the hold: held.
  for (int k = 1; k < first; ++k) REQUIRE_FALSE(a.step(k % 2 ? 0.1f : 0.9f));
  // From half of the hold on, the S3 rule ends the focus at once.
  hold_state_machine<test_hold_fit> b;
  b.seed(static_cast<std::uint64_t>(seed));
  for (int k = 1; k < first; ++k) REQUIRE_FALSE(b.step(0.1f));
  REQUIRE(b.step(0.9f));
  REQUIRE(b.hold_drawn() == b.hold_left());  // a new hold drawn for the aversion
  // p at 0.3 (it has moved towards aversion, no S3 swing above 0.5): the focus ends with its
  // hold, or patience_frames later.
  hold_state_machine<test_hold_fit> c, d;
  c.seed(static_cast<std::uint64_t>(seed));
  d.seed(static_cast<std::uint64_t>(seed));
  d.patience_frames = 30;
  for (int k = 1; k < hold; ++k) {
    REQUIRE_FALSE(c.step(0.3f));
    REQUIRE_FALSE(d.step(0.3f));
  }
  REQUIRE(c.step(0.3f));  // the hold's last frame: averted
  for (int k = 0; k < 30; ++k) REQUIRE_FALSE(d.step(0.3f));
  REQUIRE(d.step(0.3f));  // 30 frames later
  // During the patience the S3 rules end the state as soon as p allows.
  hold_state_machine<test_hold_fit> e;
  e.seed(static_cast<std::uint64_t>(seed));
  e.patience_frames = 1000;
  for (int k = 1; k <= hold; ++k) REQUIRE_FALSE(e.step(0.3f));
  for (int k = 0; k < 50; ++k) REQUIRE_FALSE(e.step(0.45f));  // under 0.5: not yet
  REQUIRE(e.step(0.55f));                                       // above the trough by > 0.2, above 0.5
  // A p that never moves towards aversion (a policy that never averts) keeps the focus.
  hold_state_machine<test_hold_fit> f;
  f.seed(static_cast<std::uint64_t>(seed));
  for (int k = 0; k < 20 * hold + 1000; ++k) REQUIRE_FALSE(f.step(0.0f));
}

TEST_CASE("dwell state machine: minimum bout durations, otherwise the S3 rules", "[gaze][state]") {
  // With both minima 0 it is s3_state_machine, frame for frame, on a random p sequence.
  rng r(4711);
  std::vector<float> p(20000);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const float prev = k ? p[k - 1] : 0.f;
    p[k] = std::min(1.f, std::max(0.f, prev + static_cast<float>(r.normal(0.0, 0.12))));
  }
  s3_state_machine a;
  dwell_state_machine<0, 0> b;
  a.reset();
  b.reset();
  std::size_t changes = 0;
  bool last = false;
  for (float x : p) {
    const bool sa = a.step(x);
    REQUIRE(sa == b.step(x));
    changes += sa != last;
    last = sa;
  }
  REQUIRE(changes > 200);  // the sequence exercises the machine
  // With minima, no bout entered by step() is shorter than its minimum (the last one may be cut).
  dwell_state_machine<40, 25> c;
  c.reset();
  std::vector<int> runs;
  bool s = false;
  int len = 0;
  for (float x : p) {
    const bool v = c.step(x);
    if (v != s) {
      runs.push_back(s ? -len : len);
      s = v;
      len = 0;
    }
    ++len;
  }
  REQUIRE(runs.size() > 50);
  for (int x : runs) {
    if (x > 0) REQUIRE(x >= 40);   // focus runs (the first starts at reset: also held)
    if (x < 0) REQUIRE(-x >= 25);  // averted runs
  }
  // force() starts a new bout: a forced focus is held for the minimum too.
  c.reset();
  c.force(true, 0.9f);
  for (int k = 0; k < 24; ++k) REQUIRE(c.step(0.0f));  // must stay averted 25 frames
  REQUIRE_FALSE(c.step(0.0f));
}

TEST_CASE("aversion features: fixed order, clamps, symmetry", "[gaze][features]") {
  struct frame {
    float mfcc[13], logfbank[26], ssc[26];
  };
  frame own{}, other{};
  for (int i = 0; i < 13; ++i) own.mfcc[i] = 100.0f + i, other.mfcc[i] = 200.0f + i;
  for (int i = 0; i < 26; ++i) own.logfbank[i] = 300.0f + i, other.logfbank[i] = 400.0f + i;
  for (int i = 0; i < 26; ++i) own.ssc[i] = 500.0f + i, other.ssc[i] = 600.0f + i;
  turn_timing t;
  t.own_speaking = true;
  t.partner_speaking = false;
  t.turn_elapsed_s = 12.0f;  // clamps at 10
  t.sentence_remaining_s = 1.5f;
  float v[k_aversion_feature_count];
  assemble_aversion_features(own, other, t, v);
  REQUIRE(v[0] == 100.0f);
  REQUIRE(v[12] == 112.0f);
  REQUIRE(v[13] == 300.0f);
  REQUIRE(v[38] == 325.0f);
  REQUIRE(v[39] == 500.0f);
  REQUIRE(v[64] == 525.0f);
  REQUIRE(v[65] == 200.0f);
  REQUIRE(v[65 + 13] == 400.0f);
  REQUIRE(v[65 + 39] == 600.0f);
  REQUIRE(v[129] == 625.0f);
  REQUIRE(v[130] == 1.0f);
  REQUIRE(v[131] == 0.0f);
  REQUIRE(v[132] == 10.0f);
  REQUIRE(v[133] == 1.5f);
  // the partner's view: swap streams; its own timing says not speaking -> times are 0
  turn_timing tp = t.with_flags_swapped();
  float w[k_aversion_feature_count];
  assemble_aversion_features(other, own, tp, w);
  for (std::size_t i = 0; i < 65; ++i) {
    REQUIRE(w[i] == v[65 + i]);
    REQUIRE(w[65 + i] == v[i]);
  }
  REQUIRE(w[130] == 0.0f);
  REQUIRE(w[131] == 1.0f);
  REQUIRE(w[132] == 0.0f);
  REQUIRE(w[133] == 0.0f);
  float small[10];
  REQUIRE(assemble_aversion_features(own, other, t, span<float>(small, 10)) == status::invalid_argument);
}

TEST_CASE("turn timing: elapsed, bridging, sentence end, streamed == offline", "[gaze][features]") {
  // speech [1.00, 3.00) with a 0.2 s pause at [2.0, 2.2) (bridged), then [4.0, 5.0)
  const std::size_t n = 700;
  std::vector<std::uint8_t> own(n, 0), other(n, 0);
  for (std::size_t i = 100; i < 300; ++i) own[i] = (i >= 200 && i < 220) ? 0 : 1;
  for (std::size_t i = 400; i < 500; ++i) own[i] = 1;
  for (std::size_t i = 320; i < 390; ++i) other[i] = 1;
  std::vector<turn_timing> off(n);
  REQUIRE(compute_turn_timing<100>(span<const std::uint8_t>(own), span<const std::uint8_t>(other),
                                   span<const interval>(), span<turn_timing>(off)) == status::ok);
  REQUIRE_FALSE(off[99].own_speaking);
  REQUIRE(off[99].turn_elapsed_s == 0.0f);
  REQUIRE(off[100].own_speaking);
  REQUIRE(off[150].turn_elapsed_s == Approx(0.50f).margin(1e-5));
  REQUIRE(off[210].turn_elapsed_s == 0.0f);                          // in the pause
  REQUIRE(off[250].turn_elapsed_s == Approx(1.50f).margin(1e-5));   // bridged: counts from 1.0
  REQUIRE(off[450].turn_elapsed_s == Approx(0.50f).margin(1e-5));   // a new turn after 1 s gap
  REQUIRE(off[350].partner_speaking);
  // VAD-based remaining, seen through the 1 s lookahead: the run [100,200) ends at 200
  REQUIRE(off[150].sentence_remaining_s == Approx(0.50f).margin(1e-5));
  REQUIRE(off[100].sentence_remaining_s == Approx(1.00f).margin(1e-5));  // end at the window's edge
  {  // a 3 s run: its end is out of the 1 s window ("far" = the clamp) until 1 s before it
    std::vector<std::uint8_t> longrun(500, 0), none(500, 0);
    for (std::size_t i = 100; i < 400; ++i) longrun[i] = 1;
    std::vector<turn_timing> lt(500);
    REQUIRE(compute_turn_timing<100>(span<const std::uint8_t>(longrun), span<const std::uint8_t>(none),
                                     span<const interval>(), span<turn_timing>(lt)) == status::ok);
    REQUIRE(lt[100].sentence_remaining_s == 10.0f);
    REQUIRE(lt[299].sentence_remaining_s == 10.0f);
    REQUIRE(lt[300].sentence_remaining_s == Approx(1.00f).margin(1e-5));
    REQUIRE(lt[350].sentence_remaining_s == Approx(0.50f).margin(1e-5));
  }
  REQUIRE(off[450].sentence_remaining_s == Approx(0.50f).margin(1e-5));
  // with transcript sentences the sentence end is exact
  const interval sent[] = {{1.0, 3.0}, {4.0, 5.0}};
  std::vector<turn_timing> with(n);
  REQUIRE(compute_turn_timing<100>(span<const std::uint8_t>(own), span<const std::uint8_t>(other),
                                   span<const interval>(sent, 2), span<turn_timing>(with)) == status::ok);
  REQUIRE(with[100].sentence_remaining_s == Approx(2.0f).margin(1e-5));
  REQUIRE(with[250].sentence_remaining_s == Approx(0.5f).margin(1e-5));
  // streaming in a different rhythm gives the same values
  turn_tracker<100> tr;
  std::vector<turn_timing> st;
  turn_timing x;
  for (std::size_t i = 0; i < n; ++i)
    if (tr.push(own[i] != 0, other[i] != 0, x)) st.push_back(x);
  while (tr.flush(x)) st.push_back(x);
  REQUIRE(st.size() == n);
  for (std::size_t i = 0; i < n; ++i) {
    REQUIRE(st[i].own_speaking == off[i].own_speaking);
    REQUIRE(st[i].turn_elapsed_s == off[i].turn_elapsed_s);
    REQUIRE(st[i].sentence_remaining_s == off[i].sentence_remaining_s);
  }
}

TEST_CASE("<no-aversion> gives no averted frame, <aversion> all averted", "[gaze][planner][tags]") {
  scene_t sc = dyad();
  const tag_span tags[] = {tag(tag_kind::no_aversion, 0, 5.0, 10.0), tag(tag_kind::aversion, 0, 12.0, 16.0)};
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(tags, 2), 7) == status::ok);
  auto r = run(p, 2000, [](double t, plan_t::input& in) {
    in.p_avert[0] = square(t, 1.0);
    in.p_avert[1] = 0.1f;
    in.speaking[0] = 1;
  });
  int averted_in_no = 0, focus_in_av = 0, averted_outside = 0;
  for (const auto& f : r.frames) {
    const double t = f.t_s;
    if (t >= 5.0 && t < 10.0) averted_in_no += f.agents[0].state;
    else if (t >= 12.0 && t < 16.0) focus_in_av += 1 - f.agents[0].state;
    else averted_outside += f.agents[0].state;
  }
  REQUIRE(averted_in_no == 0);
  REQUIRE(focus_in_av == 0);
  REQUIRE(averted_outside > 300);  // the square wave does avert outside the tags
  // invalid tags are refused with a status
  const tag_span bad_agent[] = {tag(tag_kind::aversion, 5, 0.0, 1.0)};
  REQUIRE(p.set_tags(span<const tag_span>(bad_agent, 1)) == status::out_of_range);
  const tag_span backwards[] = {tag(tag_kind::aversion, 0, 2.0, 1.0)};
  REQUIRE(p.set_tags(span<const tag_span>(backwards, 1)) == status::invalid_argument);
  plan_t q;
  REQUIRE(q.init(sc, span<const tag_span>(bad_agent, 1), 1) == status::out_of_range);
  plan_t::input in;
  plan_t::output o;
  REQUIRE(q.step(in, o) == status::not_initialized);
}

TEST_CASE("<avert-up> puts every aversion target above the partner's eye line", "[gaze][planner][tags]") {
  scene_t sc = dyad();
  add_static(sc, "floor_box", vec3(0.3f, 0.8f, 0.9f), 1.0f);  // below the eye line, very salient
  add_static(sc, "shelf", vec3(-0.5f, 2.2f, 1.0f), 0.6f);     // above
  const float eye_y = sc.agents[1].eye_midpoint().y();
  auto run_with = [&](bool tagged) {
    std::vector<tag_span> tags = {tag(tag_kind::aversion, 0, 0.0, 30.0)};
    if (tagged) tags.push_back(tag(tag_kind::avert_up, 0, 0.0, 30.0));
    plan_t p;
    REQUIRE(p.init(sc, span<const tag_span>(tags), 11) == status::ok);
    return run(p, 3000, [](double, plan_t::input& in) { in.speaking[0] = 1; });
  };
  auto r = run_with(true);
  int targets = 0, shelf = 0, ambient = 0;
  for (const auto& f : r.frames) {
    const auto& a = f.agents[0];
    REQUIRE(a.state == 1);
    REQUIRE(a.point.y() > eye_y);
    if (a.new_target) {
      ++targets;
      shelf += a.target_hotspot == 1;
      ambient += a.target_hotspot < 0 && a.target_agent < 0;
      REQUIRE(a.target_hotspot != 0);
    }
  }
  REQUIRE(targets > 20);  // the walk keeps moving (mean fixation ~0.31 s)
  REQUIRE(shelf > 0);
  REQUIRE(ambient > 0);
  // control: without the tag, some aversion targets are below the eye line
  auto c = run_with(false);
  int below = 0;
  for (const auto& f : c.frames) below += f.agents[0].point.y() < eye_y;
  REQUIRE(below > 100);
}

TEST_CASE("<look-at:NAME> makes the agent look at that hotspot", "[gaze][planner][tags]") {
  scene_t sc = dyad();
  add_static(sc, "lamp", vec3(1.0f, 2.0f, 0.6f), 0.2f);
  const tag_span tags[] = {tag(tag_kind::look_at, 0, 2.0, 4.0, 0)};
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(tags, 1), 3) == status::ok);
  auto r = run(p, 600, [](double, plan_t::input& in) { in.p_avert[0] = 0.1f; });
  for (const auto& f : r.frames) {
    const auto& a = f.agents[0];
    if (f.t_s >= 2.0 && f.t_s < 4.0) {
      REQUIRE(a.kind == target_kind::look_at);
      REQUIRE(a.target_hotspot == 0);
      REQUIRE((a.point - vec3(1.0f, 2.0f, 0.6f)).norm() < 1e-6f);
      REQUIRE(a.state == 1);
      if (f.frame == 200) {
        REQUIRE(a.new_target);
        REQUIRE(std::string(p.target_of(f, 0).name.c_str()) == "lamp");
      }
    } else {
      REQUIRE(a.kind == target_kind::focus);
      REQUIRE(a.target_agent == 1);
    }
  }
}

TEST_CASE("a hotspot whose salience jumps above 0.5 draws an idle agent's gaze", "[gaze][planner][scene]") {
  scene_t sc = dyad();
  scene_t::hotspot_type ball;
  ball.name = "ball";
  ball.keys.push_back({0.0, vec3(1.5f, 0.5f, 0.6f), 0.1f});
  ball.keys.push_back({3.0, vec3(1.5f, 0.5f, 0.6f), 0.1f});
  ball.keys.push_back({3.0, vec3(1.5f, 0.5f, 0.6f), 0.9f});  // step at 3 s
  ball.keys.push_back({6.0, vec3(-1.5f, 0.5f, 0.6f), 0.9f});  // then it moves
  sc.hotspots.push_back(ball);
  scene_t::hotspot_type dim;  // rises but stays below tau: no capture
  dim.name = "dim";
  dim.keys.push_back({0.0, vec3(-1.0f, 1.0f, 0.6f), 0.0f});
  dim.keys.push_back({2.0, vec3(-1.0f, 1.0f, 0.6f), 0.45f});
  sc.hotspots.push_back(dim);
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(), 5) == status::ok);
  auto r = run(p, 800, [](double, plan_t::input& in) { in.p_avert[0] = in.p_avert[1] = 0.05f; });
  for (const auto& f : r.frames) {
    for (int a = 0; a < 2; ++a) {
      const auto& x = f.agents[a];
      REQUIRE(x.target_hotspot != 1);
      if (f.frame < 300) REQUIRE(x.kind == target_kind::focus);
      if (f.frame == 300) {
        REQUIRE(x.kind == target_kind::look_at);
        REQUIRE(x.target_hotspot == 0);
        REQUIRE(x.new_target);
      }
      if (f.frame > 300 && f.frame < 400) {
        REQUIRE(x.target_hotspot == 0);
        // tracks the moving ball
        REQUIRE((x.point - sc.hotspots[0].position_at(f.t_s)).norm() < 1e-5f);
      }
      if (f.frame >= 401) REQUIRE(x.kind == target_kind::focus);  // capture_hold_s = 1 s
    }
  }
}

TEST_CASE("mutual gaze: an averted listener meets the speaker's look, and not otherwise", "[gaze][planner][mutual]") {
  scene_t sc = dyad();
  // A speaks throughout. B (listener) has a constant high p: it averts at once and would
  // stay averted.
  auto go = [&](bool speaker_looks_back, bool speaker_looks_first) {
    plan_t p;
    REQUIRE(p.init(sc, span<const tag_span>(), 9) == status::ok);
    return run(p, 800, [&](double t, plan_t::input& in) {
      in.speaking[0] = 1;
      in.p_avert[1] = 0.9f;
      if (speaker_looks_first) in.p_avert[0] = 0.05f;
      else in.p_avert[0] = (speaker_looks_back && t >= 2.0) ? 0.05f : 0.9f;
    });
  };
  const double reaction = planner_params{}.mutual_reaction_s;
  {
    auto r = go(true, false);
    std::int64_t a_looks = -1, b_back = -1;
    for (const auto& f : r.frames) {
      if (a_looks < 0 && f.frame > 0 && f.agents[0].state == 0) a_looks = f.frame;
      if (a_looks >= 0 && b_back < 0 && f.agents[1].state == 0) b_back = f.frame;
    }
    REQUIRE(a_looks == 200);
    REQUIRE(b_back >= 0);
    for (std::int64_t i = 1; i < a_looks; ++i) REQUIRE(r.frames[static_cast<std::size_t>(i)].agents[1].state == 1);
    const double delay = static_cast<double>(b_back - a_looks) / 100.0;
    REQUIRE(delay <= reaction + 0.011);  // bounded: the reaction time plus one frame
    REQUIRE(delay >= reaction - 0.011);
    REQUIRE(r.frames[static_cast<std::size_t>(b_back)].agents[1].target_agent == 0);
  }
  {  // the speaker never looks back: the listener stays averted
    auto r = go(false, false);
    for (std::size_t i = 1; i < r.frames.size(); ++i) REQUIRE(r.frames[i].agents[1].state == 1);
  }
  {  // the speaker was already looking before the listener averted: no forced return
    auto r = go(false, true);
    for (std::size_t i = 1; i < r.frames.size(); ++i) REQUIRE(r.frames[i].agents[1].state == 1);
  }
}

TEST_CASE("three-party: listeners follow the speaker, a speaker addresses the previous one", "[gaze][planner][nparty]") {
  scene_t sc;
  const char* names[] = {"A", "B", "C"};
  const vec3 pos[] = {vec3(0, 1.6f, 0), vec3(1.0f, 1.6f, 1.2f), vec3(-1.0f, 1.6f, 1.2f)};
  for (int i = 0; i < 3; ++i) {
    agent a;
    a.name = names[i];
    a.position = pos[i];
    vec3 c = (pos[0] + pos[1] + pos[2]) / 3.0f;
    a.facing = (c - pos[i]).normalized();
    sc.agents.push_back(a);
  }
  // turns: A [0,3), B [3.5,6), C [6.5,9), A [9.5,12)
  auto speaker = [](double t) {
    if (t < 3.0) return 0;
    if (t >= 3.5 && t < 6.0) return 1;
    if (t >= 6.5 && t < 9.0) return 2;
    if (t >= 9.5 && t < 12.0) return 0;
    return -1;
  };
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(), 13) == status::ok);
  auto r = run(p, 1250, [&](double t, plan_t::input& in) {
    const int s = speaker(t);
    if (s >= 0) in.speaking[s] = 1;
  });
  const double settle = planner_params{}.partner_min_speech_s + 0.011;
  int checked = 0;
  for (const auto& f : r.frames) {
    const int s = speaker(f.t_s);
    if (s < 0) continue;
    double onset = s == 0 ? (f.t_s < 3.0 ? 0.0 : 9.5) : (s == 1 ? 3.5 : 6.5);
    if (f.t_s < onset + settle) continue;
    for (int a = 0; a < 3; ++a) {
      if (a == s) continue;
      if (onset == 0.0) continue;  // nobody has spoken before A's first turn
      REQUIRE(f.agents[a].partner == s);
      REQUIRE(f.agents[a].kind == target_kind::focus);
      REQUIRE(f.agents[a].target_agent == s);
      REQUIRE((f.agents[a].point - sc.agents[static_cast<std::size_t>(s)].eye_midpoint()).norm() < 1e-6f);
      ++checked;
    }
    // the speaker's partner is the previous speaker
    const int prev = s == 1 ? 0 : (s == 2 ? 1 : (onset == 9.5 ? 2 : -1));
    if (prev >= 0) REQUIRE(f.agents[s].partner == prev);
  }
  REQUIRE(checked > 1200);  // 3 turns x ~2.24 s x 2 listeners x 100 Hz = ~1340
  // a partner change is a gaze shift: C's focus moves to B when B takes the turn
  bool shift = false;
  for (const auto& f : r.frames)
    if (f.t_s >= 3.5 && f.t_s < 3.5 + settle && f.agents[2].new_target && f.agents[2].target_agent == 1) shift = true;
  REQUIRE(shift);
}

TEST_CASE("style aversion_frequency 0 never averts, same seed same output, no allocation", "[gaze][planner]") {
  scene_t sc = dyad();
  sc.agents[0].style.aversion_frequency = 0.0f;
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(), 21) == status::ok);
  auto fn = [](double t, plan_t::input& in) {
    in.p_avert[0] = square(t, 0.7);
    in.p_avert[1] = square(t + 0.3, 0.9);
    in.speaking[0] = t < 5.0;
    in.speaking[1] = t >= 5.5;
  };
  auto r1 = run(p, 1000, fn);
  int b_averted = 0;
  for (const auto& f : r1.frames) {
    REQUIRE(f.agents[0].state == 0);
    b_averted += f.agents[1].state;
  }
  REQUIRE(b_averted > 100);
  // determinism: reset and rerun; a different seed differs
  p.reset();
  auto r2 = run(p, 1000, fn);
  plan_t q;
  REQUIRE(q.init(sc, span<const tag_span>(), 22) == status::ok);
  auto r3 = run(q, 1000, fn);
  bool differs = false;
  for (std::size_t i = 0; i < r1.frames.size(); ++i) {
    const auto& x = r1.frames[i].agents[1];
    const auto& y = r2.frames[i].agents[1];
    REQUIRE(x.state == y.state);
    REQUIRE(x.new_target == y.new_target);
    REQUIRE(x.point.x() == y.point.x());
    REQUIRE(x.point.y() == y.point.y());
    REQUIRE(x.point.z() == y.point.z());
    differs = differs || (r3.frames[i].agents[1].point - x.point).norm() > 1e-4f;
  }
  REQUIRE(differs);
  // the offline run() equals stepping
  std::vector<plan_t::input> ins(1000);
  for (std::size_t i = 0; i < ins.size(); ++i) fn(static_cast<double>(i) / 100.0, ins[i]);
  p.reset();
  std::vector<plan_t::output> offline;
  offline.reserve(1000);
  REQUIRE(p.run(span<const plan_t::input>(ins), [&](const plan_t::output& o) { offline.push_back(o); }) == status::ok);
  for (std::size_t i = 0; i < offline.size(); ++i)
    REQUIRE(offline[i].agents[1].point.x() == r1.frames[i].agents[1].point.x());
  // step() does not allocate
  p.reset();
  plan_t::output o;
  s3gaze_test::alloc_guard g;
  for (const auto& in : ins) (void)p.step(in, o);
  REQUIRE(g.count() == 0);
}

TEST_CASE("eyes_mouth focus alternates between the partner's eyes and mouth", "[gaze][planner]") {
  scene_t sc = dyad();
  planner_params prm;
  prm.focus = focus_mode::eyes_mouth;
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(), 4, prm) == status::ok);
  auto r = run(p, 1000, [](double, plan_t::input&) {});
  int le = 0, re = 0, mo = 0;
  for (const auto& f : r.frames) {
    const vec3 x = f.agents[0].point;
    REQUIRE(f.agents[0].state == 0);
    le += (x - sc.agents[1].left_eye()).norm() < 1e-6f;
    re += (x - sc.agents[1].right_eye()).norm() < 1e-6f;
    mo += (x - sc.agents[1].mouth()).norm() < 1e-6f;
  }
  REQUIRE(le + re + mo == 1000);
  REQUIRE(le > 100);
  REQUIRE(re > 100);
  REQUIRE(mo > 50);
  // B's left eye is at B's left: B faces -Z, so its left is -X
  REQUIRE(sc.agents[1].left_eye().x() < 0.0f);
}

// ---- target walk statistics ------------------------------------------------------------

namespace {
// Regularised lower incomplete gamma P(a, x) (series / continued fraction, NR 6.2).
double gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double gln = std::lgamma(a);
  if (x < a + 1.0) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 500; ++n) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::fabs(del) < std::fabs(sum) * 1e-15) break;
    }
    return sum * std::exp(-x + a * std::log(x) - gln);
  }
  double b = x + 1.0 - a, c = 1.0 / 1e-300, d = 1.0 / b, h = d;
  for (int i = 1; i < 500; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::fabs(c) < 1e-300) c = 1e-300;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < 1e-15) break;
  }
  return 1.0 - std::exp(-x + a * std::log(x) - gln) * h;
}
}  // namespace

TEST_CASE("walk choice frequencies match the softmax (chi-square)", "[gaze][walk]") {
  s3_target_walk w;
  const vec3 eye(0, 1.6f, 0), prev(0, 1.6f, 1.2f);
  walk_candidate c[5];
  const vec3 pts[5] = {vec3(0.3f, 1.7f, 1.2f), vec3(-0.8f, 1.2f, 1.0f), vec3(1.5f, 0.5f, 0.5f),
                       vec3(0.0f, 2.5f, 1.0f), vec3(-0.2f, 1.5f, 1.2f)};
  const float sal[5] = {0.3f, 0.8f, 1.0f, 0.5f, 0.1f};
  for (int i = 0; i < 5; ++i) c[i].point = pts[i], c[i].salience = sal[i], c[i].hotspot = i;
  for (double dur : {0.15, 0.5, 2.0}) {
    double wts[5], scratch[5];
    w.weights(eye, prev, span<const walk_candidate>(c, 5), dur, wts);
    double tot = 0.0;
    for (double x : wts) tot += x;
    // the formula, independently: s_i exp(-kappa max(1, 1/dur) |v_i - v_prev|)
    const vec3 vp = (prev - eye).normalized();
    for (int i = 0; i < 5; ++i) {
      const double d = ((pts[i] - eye).normalized() - vp).norm();
      REQUIRE(wts[i] == Approx(sal[i] * std::exp(-1.33 * std::max(1.0, 1.0 / dur) * d)).epsilon(1e-6));
    }
    rng r(1234 + static_cast<std::uint64_t>(dur * 100));
    const int N = 20000;
    int counts[5] = {};
    for (int k = 0; k < N; ++k) {
      const std::size_t i = w.choose(eye, prev, span<const walk_candidate>(c, 5), dur, r, scratch);
      REQUIRE(i < 5);
      ++counts[i];
    }
    double chi2 = 0.0;
    for (int i = 0; i < 5; ++i) {
      const double e = N * wts[i] / tot;
      chi2 += (counts[i] - e) * (counts[i] - e) / e;
    }
    // 4 degrees of freedom: the 0.999 quantile is 18.47 (fixed seeds: deterministic)
    INFO("dur " << dur << " chi2 " << chi2);
    REQUIRE(chi2 < 18.47);
  }
}

TEST_CASE("walk fixation times follow the shifted gamma (KS)", "[gaze][walk]") {
  s3_target_walk w;
  rng r(99);
  const int N = 20000;
  std::vector<double> x(N);
  for (auto& v : x) v = w.fixation(r);
  std::sort(x.begin(), x.end());
  REQUIRE(x.front() >= 0.08);
  double D = 0.0;
  for (int i = 0; i < N; ++i) {
    const double F = gamma_p(1.2394, (x[static_cast<std::size_t>(i)] - 0.08) / 0.1880);
    D = std::max({D, std::fabs(F - static_cast<double>(i) / N), std::fabs(F - static_cast<double>(i + 1) / N)});
  }
  // KS critical value at alpha = 0.001: 1.949 / sqrt(N) = 0.0138
  INFO("D = " << D);
  REQUIRE(D < 1.949 / std::sqrt(static_cast<double>(N)));
  // and the test can fail: the unshifted gamma is rejected
  double D0 = 0.0;
  for (int i = 0; i < N; ++i) {
    const double F = gamma_p(1.2394, x[static_cast<std::size_t>(i)] / 0.1880);
    D0 = std::max(D0, std::fabs(F - static_cast<double>(i) / N));
  }
  REQUIRE(D0 > 0.1);
}

TEST_CASE("ambient aversion targets: direction classes and amplitudes", "[gaze][walk]") {
  ambient_targets amb;
  rng r(5);
  const vec3 eye(0, 1.6f, 0), partner(0, 1.6f, 1.2f);
  int up = 0, down = 0, side = 0;
  const int N = 10000;
  for (int k = 0; k < N; ++k) {
    const aversion_direction d = amb.draw_direction(true, r);
    up += d == aversion_direction::up;
    down += d == aversion_direction::down;
    side += d == aversion_direction::left || d == aversion_direction::right;
    const walk_candidate c = amb.draw(eye, partner, d, 1.0, 0.5f, r);
    const vec3 v = (c.point - eye).normalized();
    const double ang = std::acos(std::min(1.0f, v.dot((partner - eye).normalized()))) * 57.29578;
    REQUIRE(ang >= 5.0 - 1e-3);
    REQUIRE(ang <= 24.4);  // floor 5 + max of the Eyes Alive law (19.1 deg at P = 1)
    REQUIRE((c.point - eye).norm() == Approx(1.2f).epsilon(1e-4));
    if (d == aversion_direction::up) REQUIRE(c.point.y() > 1.6f);
    if (d == aversion_direction::down) REQUIRE(c.point.y() < 1.6f);
    if (d == aversion_direction::left) REQUIRE(c.point.x() > 0.0f);  // A faces +Z: left = +X
    if (d == aversion_direction::right) REQUIRE(c.point.x() < 0.0f);
  }
  // cognitive mix 70/20/10 (binomial sd at N = 10000: <= 0.0046; allow 4 sd)
  REQUIRE(up / double(N) == Approx(0.7).margin(0.02));
  REQUIRE(down / double(N) == Approx(0.2).margin(0.02));
  REQUIRE(side / double(N) == Approx(0.1).margin(0.02));
}

TEST_CASE("placeholder aversion policy: looks away at turn start, back before the end", "[gaze][policy]") {
  placeholder_aversion_policy pol;
  pol.reset(1);
  float f[k_aversion_feature_count] = {};
  // not speaking first: mostly low
  f[aversion_feature::k_own_speaking] = 1.0f;
  f[aversion_feature::k_turn_elapsed] = 0.2f;
  f[aversion_feature::k_sentence_remaining] = 5.0f;
  REQUIRE(pol(f) == pol.p_high);
  f[aversion_feature::k_turn_elapsed] = 3.0f;
  f[aversion_feature::k_sentence_remaining] = 1.0f;
  REQUIRE(pol(f) == pol.p_low);
  // deterministic for a seed
  placeholder_aversion_policy a, b;
  a.reset(42);
  b.reset(42);
  float g[k_aversion_feature_count] = {};
  int highs = 0;
  for (int i = 0; i < 6000; ++i) {
    const float x = a(g), y = b(g);
    REQUIRE(x == y);
    highs += x > 0.5f;
  }
  // listening: aversion bouts of mean 1.44 s after focus gaps of mean 3.75 s -> about 28%
  // of frames (one seed, 60 s: a few bouts only, so wide bounds 10-45%)
  REQUIRE(highs > 600);
  REQUIRE(highs < 2700);
}

TEST_CASE("placeholder chain on a 10-minute synthetic dialogue: human-like focus shares", "[gaze][policy][chain]") {
  // turn-taking: log-normal turns (median 2.5 s), gaps 0.2-0.9 s, speaker change 80%
  scene_t sc = dyad();
  rng r(7);
  const std::size_t n = 60000;
  std::vector<std::uint8_t> sp[2];
  sp[0].assign(n, 0);
  sp[1].assign(n, 0);
  std::size_t t = 50;
  int who = 0;
  while (t < n) {
    const std::size_t len = static_cast<std::size_t>(r.lognormal(0.9, 0.7) * 100.0);
    for (std::size_t i = t; i < t + len && i < n; ++i) sp[who][i] = 1;
    t += len + static_cast<std::size_t>(r.uniform(0.2, 0.9) * 100.0);
    if (r.bernoulli(0.8)) who = 1 - who;
  }
  std::vector<turn_timing> tt[2];
  for (int k = 0; k < 2; ++k) {
    tt[k].resize(n);
    REQUIRE(compute_turn_timing<100>(span<const std::uint8_t>(sp[k]), span<const std::uint8_t>(sp[1 - k]),
                                     span<const interval>(), span<turn_timing>(tt[k])) == status::ok);
  }
  placeholder_aversion_policy pol[2];
  pol[0].reset(1);
  pol[1].reset(2);
  audio::feature_frame f{};  // the audio front end's frame type (values unused by the placeholder)
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(), 3) == status::ok);
  plan_t::input in;
  plan_t::output o;
  double fs[2] = {0, 0}, ns[2] = {0, 0}, fl[2] = {0, 0}, nl[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      float v[k_aversion_feature_count];
      assemble_aversion_features(f, f, tt[k][i], v);
      in.p_avert[k] = pol[k](v);
      in.speaking[k] = sp[k][i];
    }
    REQUIRE(p.step(in, o) == status::ok);
    for (int k = 0; k < 2; ++k) {
      if (sp[k][i]) ns[k] += 1, fs[k] += o.agents[k].state == 0;
      else nl[k] += 1, fl[k] += o.agents[k].state == 0;
    }
  }
  for (int k = 0; k < 2; ++k) {
    const double speak = fs[k] / ns[k], listen = fl[k] / nl[k];
    INFO("agent " << k << " P(focus|speaking) " << speak << " P(focus|listening) " << listen);
    // docs/calibration.md §1: 0.69 speaking, 0.76 listening (sd across people 0.14): a broad band
    REQUIRE(speak > 0.5);
    REQUIRE(speak < 0.82);
    REQUIRE(listen > 0.62);
    REQUIRE(listen < 0.88);
    REQUIRE(speak < listen);  // speakers look away more than listeners, as people do
  }
}

TEST_CASE("planner aversion fixations follow the shifted gamma on the frame grid (KS)", "[gaze][walk][planner]") {
  scene_t sc = dyad();
  const tag_span tags[] = {tag(tag_kind::aversion, 0, 0.0, 1e9)};
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(tags, 1), 17) == status::ok);
  plan_t::input in;
  plan_t::output o;
  std::vector<int> frames;  // frames between successive walk steps
  std::int64_t last = -1;
  for (int i = 0; i < 60000; ++i) {
    REQUIRE(p.step(in, o) == status::ok);
    if (o.agents[0].new_target) {
      if (last >= 0) frames.push_back(static_cast<int>(o.frame - last));
      last = o.frame;
    }
  }
  REQUIRE(frames.size() > 1000);
  // A step fires at the first frame at or after start + dur, so the observed duration is
  // ceil(100 dur) frames and P(observed <= k frames) = F(k / 100) exactly: compare the
  // empirical CDF with F on the grid (a KS statistic on grid points, conservative).
  std::sort(frames.begin(), frames.end());
  const double N = static_cast<double>(frames.size());
  double D = 0.0;
  std::size_t idx = 0;
  for (int k = 1; k <= frames.back(); ++k) {
    while (idx < frames.size() && frames[idx] <= k) ++idx;
    const double F = gamma_p(1.2394, std::max(0.0, (k / 100.0 - 0.08) / 0.1880));
    D = std::max(D, std::fabs(static_cast<double>(idx) / N - F));
  }
  INFO("n = " << frames.size() << " D = " << D);
  REQUIRE(D < 1.949 / std::sqrt(N));  // alpha = 0.001
}

TEST_CASE("targets out of reach: the walk skips them, a capture of one lets go after 0.3 s",
          "[gaze][planner][scene]") {
  // A at the origin faces +Z, B faces it from z = 1.2. "behind" is 180° from A's facing (in
  // front of B); "side" is 60° to A's left (in reach of both).
  scene_t sc = dyad();
  add_static(sc, "behind", vec3(0.0f, 1.6f, -2.0f), 0.9f);
  add_static(sc, "side", vec3(1.7f, 1.6f, 1.0f), 0.3f);
  scene_t::hotspot_type flash;  // salience jump at 3 s, behind A
  flash.name = "flash";
  flash.keys.push_back({0.0, vec3(0.3f, 1.6f, -2.0f), 0.1f});
  flash.keys.push_back({3.0, vec3(0.3f, 1.6f, -2.0f), 0.1f});
  flash.keys.push_back({3.0, vec3(0.3f, 1.6f, -2.0f), 0.9f});
  sc.hotspots.push_back(flash);
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(), 11) == status::ok);
  auto r = run(p, 6000, [](double t, plan_t::input& in) { in.p_avert[0] = in.p_avert[1] = square(t, 1.5); });
  int a_behind = 0, b_behind = 0, a_flash = 0, b_flash = 0;
  for (const auto& f : r.frames) {
    if (f.agents[0].target_hotspot == 0) ++a_behind;
    if (f.agents[1].target_hotspot == 0) ++b_behind;
    if (f.agents[0].target_hotspot == 2) ++a_flash;
    if (f.agents[1].target_hotspot == 2) ++b_flash;
  }
  INFO("frames on 'behind': A " << a_behind << ", B " << b_behind << "; on 'flash': A " << a_flash << ", B " << b_flash);
  CHECK(a_behind == 0);  // never chosen by A's walk
  CHECK(b_behind > 0);   // B's walk does choose it
  CHECK(a_flash == 30);  // captured at 3 s, let go after 0.3 s
  CHECK(b_flash >= 100);  // in reach of B: held for capture_hold_s (1 s; then the walk may keep it)
}

TEST_CASE("a hotspot that moves out of reach is let go by the walk", "[gaze][planner][scene]") {
  // One salient hotspot 1.5 m from A (at the origin, facing +Z), swinging between 10° and 130°
  // to A's left every 8 s: in reach (within 95° of the facing) most of the time, out of reach
  // otherwise. Whenever A's target is the hotspot, the hotspot is in reach at that frame.
  scene_t sc = dyad();
  scene_t::hotspot_type h;
  h.name = "swing";
  const double pi = 3.14159265358979323846;
  auto angle_at = [&](double t) { return (70.0 + 60.0 * std::sin(2.0 * pi * t / 8.0)) * pi / 180.0; };
  for (int k = 0; k <= 60; ++k) {
    const double t = 1.0 * k, ang = angle_at(t);
    h.keys.push_back({t, vec3(static_cast<float>(1.5 * std::sin(ang)), 1.6f, static_cast<float>(1.5 * std::cos(ang))), 1.0f});
  }
  sc.hotspots.push_back(h);
  plan_t p;
  REQUIRE(p.init(sc, span<const tag_span>(), 13) == status::ok);
  auto r = run(p, 6000, [](double t, plan_t::input& in) { in.p_avert[0] = in.p_avert[1] = square(t, 1.5); });
  int on = 0, on_out_of_reach = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    if (r.frames[i].agents[0].target_hotspot != 0) continue;
    ++on;
    const vec3 q = sc.hotspots[0].position_at(static_cast<double>(i) / 100.0);
    const double deg = std::atan2(static_cast<double>(q.x()), static_cast<double>(q.z())) * 180.0 / pi;
    worst = std::max(worst, deg);
    if (deg > 95.0 + 0.5) ++on_out_of_reach;  // one frame of motion (≤ 0.4°) of slack
  }
  INFO("frames on the hotspot " << on << ", of them out of reach " << on_out_of_reach << "; farthest " << worst << " deg");
  CHECK(on > 100);  // the walk does choose it while in reach
  CHECK(on_out_of_reach == 0);
}
