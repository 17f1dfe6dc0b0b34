// SPDX-License-Identifier: MIT
// gaze::face_scanner (gaze/face_scan.hpp): fixation durations and fixation-to-fixation
// amplitudes against the conversation statistics it is built on (Dembinsky et al. 2024:
// speaking median 178 ms and 1.95 deg, listening 211 ms and 0.85 deg), points on the partner's
// face, a moving partner, determinism.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <s3gaze/gaze/face_scan.hpp>

namespace {

using s3gaze::vec3;
using s3gaze::gaze::agent;
using s3gaze::gaze::face_scan_params;
using s3gaze::gaze::face_scanner;

double median(std::vector<double> v) {
  REQUIRE(!v.empty());
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double angle_deg(const vec3& from, const vec3& a, const vec3& b) {
  const vec3 u = (a - from).normalized(), w = (b - from).normalized();
  const double c = std::max(-1.0, std::min(1.0, static_cast<double>(u.dot(w))));
  return std::acos(c) * 180.0 / 3.14159265358979323846;
}

agent make(const char* name, float x, float fx) {
  agent g;
  g.name = name;
  g.position = vec3(x, 1.6f, 0.f);
  g.facing = vec3(fx, 0.f, 0.f);
  return g;
}

struct scan_stats {
  std::vector<double> durations, amplitudes;
  float max_u = 0, min_v = 1, max_v = -1;  // fixation points in the face's frame
};

// 10 ms ticks for `seconds` of focus on `face`; a fixation's duration is the time between
// the ticks that start consecutive fixations.
scan_stats run(bool speaking, double seconds, std::uint64_t seed, const agent& me, const agent& face) {
  face_scanner s;
  s.reset(face_scan_params{}, seed);
  scan_stats r;
  double t_start = 0;
  vec3 prev(0, 0, 0);
  bool have = false;
  for (long k = 0; k * 0.01 < seconds; ++k) {
    const double t = k * 0.01;
    bool fresh = false;
    const vec3 p = s.step(t, me, face, 1, speaking, false, fresh);
    const vec3 local = p - face.position;
    const float u = local.dot(face.left()), v = local.y();
    r.max_u = std::max(r.max_u, std::abs(u));
    r.min_v = std::min(r.min_v, v);
    r.max_v = std::max(r.max_v, v);
    if (fresh) {
      if (have) {
        r.durations.push_back(t - t_start);
        r.amplitudes.push_back(angle_deg(me.position, prev, p));
      }
      have = true;
      t_start = t;
      prev = p;
    }
  }
  return r;
}

}  // namespace

TEST_CASE("face scan: fixation durations and amplitudes follow the conversation statistics", "[face_scan]") {
  const agent me = make("me", -0.6f, 1.f), face = make("face", 0.6f, -1.f);  // 1.2 m apart
  const scan_stats sp = run(true, 600.0, 11, me, face), li = run(false, 600.0, 11, me, face);
  INFO("speaking: " << sp.durations.size() << " fixations, median " << median(sp.durations) << " s, "
                    << median(sp.amplitudes) << " deg");
  INFO("listening: " << li.durations.size() << " fixations, median " << median(li.durations) << " s, "
                     << median(li.amplitudes) << " deg");
  REQUIRE(sp.durations.size() > 2000);
  REQUIRE(li.durations.size() > 2000);
  // Durations are whole 10 ms ticks (a fixation ends at the first tick at or after its
  // drawn end), so each is 0-10 ms longer than drawn: medians within 10 ms + 5 %.
  CHECK(median(sp.durations) == Approx(0.178 + 0.005).margin(0.005 + 0.009));  // 10 ms ticks: +0-10 ms
  CHECK(median(li.durations) == Approx(0.211 + 0.005).margin(0.005 + 0.011));
  // Amplitudes: the speaking spread is clipped a little by the face's edges; within 15 %.
  CHECK(median(sp.amplitudes) == Approx(1.95).epsilon(0.15));
  CHECK(median(li.amplitudes) == Approx(0.85).epsilon(0.15));
  CHECK(median(sp.amplitudes) > 1.8 * median(li.amplitudes));  // speakers make larger shifts
  // On the face: within the eyes' outer corners + 1 cm, 1.5 cm above the eyes, 1 cm below the mouth.
  const s3gaze::gaze::rig_offsets rig{};
  CHECK(sp.max_u <= 0.5f * rig.interocular_m + 0.01f + 1e-5f);
  CHECK(sp.max_v <= 0.015f + 1e-5f);
  CHECK(sp.min_v >= rig.mouth_from_eyes.y() - 0.01f - 1e-5f);
  CHECK(sp.max_u > 0.03f);  // it does scan across the eyes
}

TEST_CASE("face scan: the fixation point follows a moving partner, deterministic, restarts after idle", "[face_scan]") {
  const agent me = make("me", -0.6f, 1.f);
  agent face = make("face", 0.6f, -1.f);
  face_scanner a, b;
  a.reset(face_scan_params{}, 5);
  b.reset(face_scan_params{}, 5);
  bool fa = false, fb = false;
  const vec3 p0 = a.step(0.0, me, face, 1, false, false, fa);
  CHECK(fa);
  const vec3 q0 = b.step(0.0, me, face, 1, false, false, fb);
  CHECK((p0 - q0).norm() == 0.f);
  // The partner steps 10 cm forward within the fixation: the point moves with it.
  agent moved = face;
  moved.position = face.position + vec3(0.f, 0.f, 0.1f);
  const vec3 p1 = a.step(0.01, me, moved, 1, false, false, fa);
  CHECK_FALSE(fa);  // the shortest draw is well above 10 ms for these parameters (p < 1e-3)
  CHECK((p1 - p0 - vec3(0.f, 0.f, 0.1f)).norm() < 1e-5f);
  // After idle (an aversion), the next focus is a new fixation.
  a.idle();
  (void)a.step(0.02, me, moved, 1, false, false, fa);
  CHECK(fa);
  // A new target is a new fixation too.
  (void)a.step(0.03, me, moved, 2, false, false, fa);
  CHECK(fa);
}

TEST_CASE("face scan: parameters are validated", "[face_scan]") {
  face_scan_params p;
  CHECK(p.valid());
  p.speaking_median_s = 0;
  CHECK_FALSE(p.valid());
  p = face_scan_params{};
  p.listening_amplitude_deg = -1;
  CHECK_FALSE(p.valid());
  p = face_scan_params{};
  p.centre_toward_mouth = 2;
  CHECK_FALSE(p.valid());
}
