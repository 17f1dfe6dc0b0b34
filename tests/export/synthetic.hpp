// SPDX-License-Identifier: MIT
// tests/export/synthetic.hpp: a small deterministic two-agent animation for the exporter tests.
#pragma once

#include <cmath>
#include <string>

#include <s3gaze/core/math.hpp>
#include <s3gaze/io/animation.hpp>

namespace s3gaze_test {

/// Two agents facing each other, smooth head/eye motion (sines with distinct rates), gaze
/// aversion episodes, blinks and alternating speech; one static and one moving hotspot.
inline s3gaze::io::animation synthetic_animation(std::size_t frames = 90, double fps = 30.0) {
  using namespace s3gaze;
  io::animation a;
  a.fps = fps;
  a.frame_count = frames;
  a.target_names = {"alice", "bob", "window", "ball"};
  a.audio = "dialogue.wav";
  const char* names[2] = {"alice", "bob"};
  for (int g = 0; g < 2; ++g) {
    io::agent_track t;
    t.name = names[g];
    t.position = {{g == 0 ? -0.6f : 0.6f, 1.6f, 0.f}};
    t.facing_yaw = static_cast<float>(g == 0 ? k_pi / 2 : -k_pi / 2);  // face each other along X
    t.audio = std::string(names[g]) + ".wav";
    for (std::size_t k = 0; k < frames; ++k) {
      const double s = static_cast<double>(k) / fps;
      pipeline::agent_frame f = pipeline::neutral_frame();
      const double ph = g * 1.3;
      f.head[0] = static_cast<float>(deg2rad(8.0 * std::sin(1.7 * s + ph)));    // pitch
      f.head[1] = static_cast<float>(deg2rad(20.0 * std::sin(0.9 * s + ph)));   // yaw
      f.head[2] = static_cast<float>(deg2rad(4.0 * std::sin(2.3 * s + ph)));    // roll
      f.eye_left[0] = static_cast<float>(deg2rad(-10.0 * std::sin(3.1 * s + ph)));
      f.eye_left[1] = static_cast<float>(deg2rad(25.0 * std::sin(2.0 * s + ph)));
      f.eye_right[0] = f.eye_left[0];
      f.eye_right[1] = static_cast<float>(deg2rad(25.0 * std::sin(2.0 * s + ph) - 2.0));
      f.look_at[0] = static_cast<float>(g == 0 ? 0.6 : -0.6);
      f.look_at[1] = static_cast<float>(1.6 + 0.1 * std::sin(s));
      f.look_at[2] = static_cast<float>(0.2 * std::cos(s));
      f.state = static_cast<std::uint8_t>(((k / 20) + static_cast<std::size_t>(g)) % 3 == 0 ? 1 : 0);
      f.p_avert = static_cast<float>(0.5 + 0.45 * std::sin(0.7 * s + ph));
      f.blink = (k % 45) < 4 ? static_cast<float>(1.0 - std::fabs(static_cast<double>(k % 45) - 1.5) / 2.0) : 0.f;
      f.target = static_cast<std::int16_t>(f.state ? 2 + static_cast<int>(k % 2) : 1 - g);
      f.speech = ((k / 30) % 2) == static_cast<std::size_t>(g) ? 1.f : 0.f;
      pipeline::set_lids(f);
      t.frames.push_back(f);
    }
    a.agents.push_back(std::move(t));
  }
  io::hotspot_track w;
  w.name = "window";
  w.positions = {{{0.f, 1.8f, 2.f}}};
  a.hotspots.push_back(w);
  io::hotspot_track b;
  b.name = "ball";
  for (std::size_t k = 0; k < frames; ++k)
    b.positions.push_back({{static_cast<float>(0.5 * std::sin(static_cast<double>(k) / fps)), 1.0f, -1.f}});
  a.hotspots.push_back(b);
  return a;
}

}  // namespace s3gaze_test
