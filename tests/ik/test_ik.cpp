// SPDX-License-Identifier: MIT
// Tests of ik/: angle conventions, eye angles with vergence and limits, head contribution.
#include <catch2/catch.hpp>

#include <cmath>

#include <s3gaze/core/rng.hpp>
#include <s3gaze/ik/ik.hpp>

using namespace s3gaze;
using namespace s3gaze::ik;

namespace {
double deg(double r) { return rad2deg(r); }
double rad(double d) { return deg2rad(d); }
}  // namespace

TEST_CASE("angle conventions follow docs/conventions.md", "[ik][angles]") {
  // yaw positive toward the character's left (+X), pitch positive downward, roll positive
  // tilting the top of the head toward the character's right (-X).
  const vec3d f = head_rotation({0.0, rad(30), 0.0}) * vec3d(0, 0, 1);
  CHECK(f.x() > 0.4);
  const vec3d d = head_rotation({rad(30), 0.0, 0.0}) * vec3d(0, 0, 1);
  CHECK(d.y() < -0.4);
  const vec3d up = head_rotation({0.0, 0.0, rad(30)}) * vec3d(0, 1, 0);
  CHECK(up.x() < -0.4);
  // direction() == rotation of +Z, and angles_of() inverts it
  rng r(7);
  for (int i = 0; i < 1000; ++i) {
    const double y = r.uniform(-3.1, 3.1), p = r.uniform(-1.5, 1.5), ro = r.uniform(-1.5, 1.5);
    const vec3d a = direction(y, p), b = head_rotation({p, y, ro}) * vec3d(0, 0, 1);
    REQUIRE((a - b).norm() < 1e-12);
    const yaw_pitch back = angles_of(a * 3.7);
    REQUIRE(std::fabs(back.yaw - y) < 1e-9);
    REQUIRE(std::fabs(back.pitch - p) < 1e-9);
    const head_angles h = head_angles_of(head_rotation({p, y, ro}));
    REQUIRE(std::fabs(h.yaw - y) < 1e-9);
    REQUIRE(std::fabs(h.pitch - p) < 1e-9);
    REQUIRE(std::fabs(h.roll - ro) < 1e-9);
  }
  CHECK(angles_of(vec3d(0, 0, 0)).yaw == 0.0);
  CHECK(std::fabs(wrap_pi(rad(190)) - rad(-170)) < 1e-12);
  // angles_near keeps the branch of the hint for directions behind
  CHECK(angles_near(vec3d(-1e-3, 0, -1), rad(170)).yaw > rad(179));
  CHECK(angles_near(vec3d(1e-3, 0, -1), rad(-170)).yaw < rad(-179));
}

TEST_CASE("eye angles converge on the look-at point and respect the motor range", "[ik][eyes]") {
  const eye_rig rig;
  const eye_limits lim;
  const vec3d pivot(0.3, 1.5, -0.2);
  rng r(11);
  SECTION("vergence: a near point straight ahead turns both eyes inward") {
    const vec3d target = pivot + rig.center_offset + vec3d(0, 0, 0.4);
    const eye_pair e = eye_angles(mat3d::Identity(), pivot, rig, target, lim);
    CHECK(e.left.yaw < 0.0);   // the left eye (at +X) turns toward -X
    CHECK(e.right.yaw > 0.0);
    CHECK(std::fabs(e.left.yaw + e.right.yaw) < 1e-12);
    CHECK(deg(e.right.yaw) == Approx(deg(std::atan2(0.0315, 0.4))).margin(1e-9));
    CHECK_FALSE(e.clamped);
  }
  SECTION("each unclamped eye's line of sight passes through the target, any head transform") {
    for (int i = 0; i < 2000; ++i) {
      const mat3d wfh = rot_y(r.uniform(-3.1, 3.1)) * rot_x(r.uniform(-1.5, 1.5)) * rot_z(r.uniform(-3, 3));
      const yaw_pitch want{r.uniform(-0.7, 0.7), r.uniform(-0.55, 0.55)};
      const double dist = r.uniform(0.3, 5.0);
      const vec3d eye_l = pivot + wfh * rig.left_offset();
      const vec3d target = eye_l + wfh * direction(want) * dist;
      const eye_pair e = eye_angles(wfh, pivot, rig, target, lim);
      REQUIRE(std::fabs(e.left.yaw - want.yaw) < 1e-9);
      REQUIRE(std::fabs(e.left.pitch - want.pitch) < 1e-9);
      const vec3d eye_r = pivot + wfh * rig.right_offset();
      if (!e.clamped) {
        REQUIRE(angle_between(eye_direction_world(wfh, e.right), target - eye_r) < 1e-9);
      }
      REQUIRE(lim.contains(e.left));
      REQUIRE(lim.contains(e.right));
    }
  }
  SECTION("targets out of range or behind: clamped, finite, no flip") {
    eye_pair prev;
    for (int i = -100; i <= 100; ++i) {
      // sweep across the back of the head, left to right
      const vec3d target = pivot + vec3d(-0.001 * i, 0.0, -2.0);
      const eye_pair e = eye_angles(mat3d::Identity(), pivot, rig, target, lim, prev);
      REQUIRE(std::isfinite(e.left.yaw));
      REQUIRE(std::isfinite(e.left.pitch));
      REQUIRE(e.clamped);
      REQUIRE(lim.contains(e.left));
      if (i > -100) REQUIRE(std::fabs(e.left.yaw - prev.left.yaw) < 1e-12);  // stays on its side
      prev = e;
    }
    const eye_pair inside = eye_angles(mat3d::Identity(), pivot, rig, pivot + rig.left_offset(), lim);
    CHECK(std::isfinite(inside.left.yaw));
    CHECK(std::isfinite(inside.left.pitch));
  }
}

namespace {
// Numerical minimisation of an objective over (yaw, pitch): cyclic golden-section line search
// on each coordinate, repeated until the step is tiny. It does not use the closed form.
template <class F>
yaw_pitch minimise(F f) {
  double x[2] = {0.0, 0.0};
  for (int sweep = 0; sweep < 60; ++sweep) {
    for (int c = 0; c < 2; ++c) {
      double a = -3.5, b = 3.5;
      const double g = 0.6180339887498949;
      double x1 = b - g * (b - a), x2 = a + g * (b - a);
      auto eval = [&](double v) {
        double y[2] = {x[0], x[1]};
        y[c] = v;
        return f(yaw_pitch{y[0], y[1]});
      };
      double f1 = eval(x1), f2 = eval(x2);
      for (int it = 0; it < 200 && b - a > 1e-12; ++it) {
        if (f1 < f2) {
          b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = eval(x1);
        } else {
          a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = eval(x2);
        }
      }
      x[c] = 0.5 * (a + b);
    }
  }
  return {x[0], x[1]};
}
}  // namespace

TEST_CASE("closed-form head contribution equals a numerical minimisation", "[ik][head]") {
  head_contribution<> hc;
  rng r(3);
  const gaze_kind kinds[] = {gaze_kind::focus, gaze_kind::look_at, gaze_kind::avert,
                             gaze_kind::avert_cognitive, gaze_kind::avert_intimacy};
  for (int i = 0; i < 300; ++i) {
    head_query q;
    q.gaze = {r.uniform(-2.0, 2.0), r.uniform(-1.0, 1.0)};
    q.current_head = {r.uniform(-1.2, 1.2), r.uniform(-0.7, 0.7)};
    q.dwell_s = (i % 7 == 0) ? -1.0 : r.uniform(0.0, 2.5);
    q.kind = kinds[i % 5];
    if (i % 3 == 0) hc.weights = head_weights{r.uniform(0.1, 2.0), r.uniform(0.0, 2.0), r.uniform(0.0, 2.0)};
    const yaw_pitch closed = hc.solve_unconstrained(q);
    const yaw_pitch num = minimise([&](const yaw_pitch& th) { return hc.objective(th, q); });
    // golden section to 1e-12 on a quadratic: agreement to 1e-6 rad is far inside float use
    REQUIRE(std::fabs(closed.yaw - num.yaw) < 1e-6);
    REQUIRE(std::fabs(closed.pitch - num.pitch) < 1e-6);
    REQUIRE(hc.objective(closed, q) <= hc.objective(num, q) + 1e-12);
  }
}

TEST_CASE("default head share: none for small shifts, a growing share for large ones", "[ik][head]") {
  const head_contribution<> hc;
  auto share = [&](double amp_deg, gaze_kind k, bool vertical = false) {
    head_query q;
    q.gaze = vertical ? yaw_pitch{0.0, rad(amp_deg)} : yaw_pitch{rad(amp_deg), 0.0};
    q.dwell_s = 2.0;  // a held gaze
    q.kind = k;
    const yaw_pitch h = hc.solve(q);
    return vertical ? h.pitch / q.gaze.pitch : h.yaw / q.gaze.yaw;
  };
  // Issue 6 "Done when": under 10% at 10 degrees and over 30% at 40 degrees with the defaults.
  CHECK(share(10, gaze_kind::focus) < 0.10);
  CHECK(share(-10, gaze_kind::focus) < 0.10);
  CHECK(share(40, gaze_kind::focus) > 0.30);
  CHECK(share(-40, gaze_kind::focus) > 0.30);
  CHECK(share(10, gaze_kind::focus, true) < 0.10);
  CHECK(share(40, gaze_kind::focus, true) > 0.25);
  // cognitive aversions carry more head than intimacy aversions (docs/calibration.md §2)
  CHECK(share(40, gaze_kind::avert_cognitive) > share(40, gaze_kind::avert_intimacy) + 0.15);
  // growing with amplitude
  double prev = -1.0;
  for (int a = 5; a <= 100; a += 5) {
    const double s = share(a, gaze_kind::focus);
    REQUIRE(s >= prev - 1e-12);
    prev = s;
  }
  // a short glance (dwell 0.2 s) keeps the head nearer where it was than a held gaze
  head_query q;
  q.gaze = {rad(40), 0.0};
  q.dwell_s = 0.2;
  const double glance = hc.solve(q).yaw;
  q.dwell_s = 3.0;
  CHECK(glance < hc.solve(q).yaw);
  INFO("share at 10 deg " << share(10, gaze_kind::focus) << ", at 40 deg " << share(40, gaze_kind::focus));
  CHECK(true);
}

TEST_CASE("head solution keeps the eyes inside their reach and the head inside its range", "[ik][head]") {
  const head_contribution<> hc;
  rng r(5);
  for (int i = 0; i < 5000; ++i) {
    head_query q;
    // any gaze the head range plus the eye reach covers (head ±75°, 45° up, 50° down; eyes
    // their comfortable 24° / 20°)
    const double ymax = hc.limits.yaw_max + hc.eye_reach.yaw_max;
    q.gaze = {r.uniform(-ymax, ymax), r.uniform(-(hc.limits.pitch_up + hc.eye_reach.pitch_up),
                                                 hc.limits.pitch_down + hc.eye_reach.pitch_down)};
    q.current_head = {r.uniform(-rad(75), rad(75)), r.uniform(-rad(45), rad(50))};
    q.dwell_s = r.uniform(-0.5, 2.0);
    q.kind = static_cast<gaze_kind>(r.uniform_int(5));
    const yaw_pitch h = hc.solve(q);
    REQUIRE(hc.limits.contains(head_angles{h.pitch, h.yaw, 0.0}));
    REQUIRE(std::fabs(q.gaze.yaw - h.yaw) <= hc.eye_reach.yaw_max + 1e-12);
    REQUIRE(q.gaze.pitch - h.pitch <= hc.eye_reach.pitch_down + 1e-12);
    REQUIRE(q.gaze.pitch - h.pitch >= -hc.eye_reach.pitch_up - 1e-12);
  }
}

namespace {
struct learned_like_policy {  // a replacement θ_p: the head takes half of everything
  struct params_type {
    double share = 0.5;
  };
  static yaw_pitch most_probable(const yaw_pitch& g, gaze_kind, const params_type& p) noexcept {
    return {p.share * g.yaw, p.share * g.pitch};
  }
};
struct not_a_policy {};
}  // namespace

TEST_CASE("the θ_p policy is replaceable and checked at compile time", "[ik][head]") {
  static_assert(ik::detail::is_head_policy<default_head_policy>::value, "");
  static_assert(ik::detail::is_head_policy<learned_like_policy>::value, "");
  static_assert(!ik::detail::is_head_policy<not_a_policy>::value, "");
  head_contribution<learned_like_policy> hc;
  hc.weights = {1.0, 0.0, 0.0};
  head_query q;
  q.gaze = {rad(20), rad(10)};
  const yaw_pitch h = hc.solve(q);
  CHECK(h.yaw == Approx(rad(10)));
  CHECK(h.pitch == Approx(rad(5)));
}
