// SPDX-License-Identifier: MIT
// The upper-lid law (motion/eyelid.hpp): the lid follows the eye's pitch (down 1:1, up 0.8:1,
// closed at 50 deg down), a blink closes it fully, and each eye's lid follows its own pitch.
#include <cmath>

#include <catch2/catch.hpp>

#include "s3gaze/core/math.hpp"
#include "s3gaze/motion/eyelid.hpp"
#include "s3gaze/pipeline/animation.hpp"

using namespace s3gaze;

namespace {
float rad(double deg) { return static_cast<float>(deg2rad(deg)); }
}  // namespace

TEST_CASE("eyelid: the lid lowers with down gaze at gain 1 and rises with up gaze at gain 0.8", "[motion][eyelid]") {
  CHECK(motion::upper_lid_closure(0.f, 0.f) == 0.f);
  for (double p : {2.0, 10.0, 20.0, 35.0}) {
    CAPTURE(p);
    // Lid rotation (closure x 50 deg) per degree of eye pitch.
    CHECK(motion::upper_lid_closure(rad(p), 0.f) * 50.0 / p == Approx(1.0).epsilon(1e-5));
    CHECK(motion::upper_lid_closure(rad(-p), 0.f) * 50.0 / -p == Approx(0.8).epsilon(1e-5));
    CHECK(motion::upper_lid_closure(rad(p), 0.f) > 0.f);   // lower when looking down
    CHECK(motion::upper_lid_closure(rad(-p), 0.f) < 0.f);  // raised when looking up
  }
  // Monotone in pitch; bounded: closed at 50 deg down, raised at most 0.56 (0.8 x 35 / 50).
  float prev = -10.f;
  for (int d = -60; d <= 60; ++d) {
    const float c = motion::upper_lid_closure(rad(d), 0.f);
    CHECK(c >= prev);
    prev = c;
  }
  CHECK(motion::upper_lid_closure(rad(50.0), 0.f) == Approx(1.0).epsilon(1e-6));
  CHECK(motion::upper_lid_closure(rad(70.0), 0.f) == 1.f);
  CHECK(motion::k_lid_raise_max == Approx(0.56).epsilon(1e-5));
  CHECK(motion::upper_lid_closure(rad(-35.0), 0.f) == Approx(-0.56).epsilon(1e-5));
  CHECK(motion::upper_lid_closure(rad(-60.0), 0.f) == -motion::k_lid_raise_max);
  CHECK(motion::upper_lid_closure(std::nanf(""), 0.f) == 0.f);
}

TEST_CASE("eyelid: a blink closes the lid fully whatever the gaze, and is partly hidden by down gaze",
          "[motion][eyelid]") {
  for (double p : {-35.0, -10.0, 0.0, 10.0, 35.0}) {
    CAPTURE(p);
    CHECK(motion::upper_lid_closure(rad(p), 1.f) == Approx(1.0).epsilon(1e-6));
    CHECK(motion::upper_lid_closure(rad(p), 2.f) == Approx(1.0).epsilon(1e-6));  // blink clamped
    // Half a blink closes half of what is left: c = g + (1 - g) / 2.
    const float g = motion::upper_lid_closure(rad(p), 0.f);
    CHECK(motion::upper_lid_closure(rad(p), 0.5f) == Approx(g + (1.f - g) * 0.5f).epsilon(1e-6));
  }
  // The blink's visible travel (closure at blink 1 minus at blink 0) shrinks with down gaze.
  const auto travel = [](double p) { return motion::upper_lid_closure(rad(p), 1.f) - motion::upper_lid_closure(rad(p), 0.f); };
  CHECK(travel(0.0) == Approx(1.0));
  CHECK(travel(20.0) == Approx(0.6).epsilon(1e-5));
  CHECK(travel(20.0) < travel(10.0));
  CHECK(travel(-20.0) > travel(0.0));
  CHECK(motion::upper_lid_closure(0.f, -1.f) == 0.f);  // negative blink: none
}

TEST_CASE("eyelid: set_lids gives each eye the lid of its own pitch", "[motion][eyelid][pipeline]") {
  pipeline::agent_frame f = pipeline::neutral_frame();
  CHECK(f.lid[0] == 0.f);
  CHECK(f.lid[1] == 0.f);
  f.eye_left[0] = rad(20.0);
  f.eye_right[0] = rad(-10.0);
  f.eye_left[1] = rad(30.0);  // yaw does not move the lid
  pipeline::set_lids(f);
  CHECK(f.lid[0] == Approx(0.4).epsilon(1e-5));
  CHECK(f.lid[1] == Approx(-0.16).epsilon(1e-5));
  f.blink = 1.f;
  pipeline::set_lids(f);
  CHECK(f.lid[0] == Approx(1.0));
  CHECK(f.lid[1] == Approx(1.0));
  // constexpr: usable at compile time.
  static_assert(motion::upper_lid_closure(0.f, 0.f) == 0.f, "level gaze, no blink: the level lid");
  static_assert(motion::upper_lid_closure(0.3f, 1.f) == 1.f, "a full blink closes the lid");
}
