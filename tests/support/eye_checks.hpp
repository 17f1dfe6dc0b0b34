// SPDX-License-Identifier: MIT
// Eye-in-head statistics of pipeline frames (issue 27, "where the eyes rest in the head" and
// "no impossible eye movements"), per eye, measured exactly as the human-timing table of
// docs/models.md measures them: training::measure_agent (training/s3gaze/training/
// human_timing.hpp has the definitions: eccentricity = angle between the eye's direction and
// the head's forward; at the motor limit = an eye angle within `at_limit_within_deg` of the
// motor range; saccade = a run of frames whose eye-in-head speed exceeds `saccade_speed_deg_s`,
// from the frame before to the last) with the thresholds of models/data/human_timing_targets.json
// (25° and 30°, 1°, 30 °/s). One eye at a time: the frames are given to measure_agent with the
// other eye replaced by this one, so its pooled eye figures are this eye's.
#pragma once

#include <algorithm>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <s3gaze/pipeline/animation.hpp>
#include <s3gaze/training/human_timing.hpp>

namespace s3gaze_test {

struct eye_stats {
  bool ok = false;  ///< the definitions were read and measure_agent succeeded
  std::size_t frames = 0;
  double share_over_30 = 0.0, share_over_25 = 0.0;  ///< fractions of frames (0..1)
  double longest_at_limit_s = 0.0;
  std::size_t saccades = 0;
  double max_saccade_deg = 0.0;
  double peak_speed_deg_s = 0.0;

  std::string str() const {
    std::ostringstream o;
    o << frames << " frames: ecc > 30 deg " << 100.0 * share_over_30 << " %, > 25 deg " << 100.0 * share_over_25
      << " %; longest at the motor limit " << longest_at_limit_s << " s; " << saccades << " saccades, largest "
      << max_saccade_deg << " deg; peak speed " << peak_speed_deg_s << " deg/s";
    return o.str();
  }
};

/// The definitions' thresholds from models/data/human_timing_targets.json (S3GAZE_SOURCE_DIR).
inline s3gaze::training::timing_definitions timing_definitions_from_repo() {
  s3gaze::training::timing_definitions d;
  std::ifstream f(std::string(S3GAZE_SOURCE_DIR) + "/models/data/human_timing_targets.json");
  if (!f) return d;  // invalid (all zero): measure_agent refuses it
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.contains("definitions")) return d;
  if (s3gaze::training::timing_definitions_from_json(j["definitions"], d) != nullptr)
    return s3gaze::training::timing_definitions{};  // invalid (all zero): measure_agent refuses it
  return d;
}

/// Statistics of one eye (right = false: eye_left) of agent `a` in frames[k * agents + a].
inline eye_stats eye_in_head_stats(const std::vector<s3gaze::pipeline::agent_frame>& frames, std::size_t agents,
                                   std::size_t a, bool right, double fps) {
  eye_stats s;
  const std::size_t n = agents ? frames.size() / agents : 0;
  std::vector<s3gaze::pipeline::agent_frame> self(n);
  for (std::size_t k = 0; k < n; ++k) {
    self[k] = frames[k * agents + a];
    float* keep = right ? self[k].eye_right : self[k].eye_left;
    float* other = right ? self[k].eye_left : self[k].eye_right;
    std::copy(keep, keep + 2, other);
  }
  s3gaze::training::timing_raw raw;
  // the partner only matters for the head figures, which are not used here
  if (s3gaze::training::measure_agent(self, self, {}, fps, timing_definitions_from_repo(), raw) !=
      s3gaze::status::ok)
    return s;
  const s3gaze::training::timing_figures f = s3gaze::training::summarize(raw);
  s.ok = true;
  s.frames = n;
  s.share_over_25 = f.share_above[0];
  s.share_over_30 = f.share_above[1];
  s.longest_at_limit_s = f.longest_at_limit_s;
  s.saccades = f.saccade_amp.n / 2;  // each counted once per (identical) eye
  s.max_saccade_deg = f.saccade_amp.max;
  s.peak_speed_deg_s = f.saccade_peak.max;
  return s;
}

/// Issue 27's eye targets, checked on each eye of each agent of frames[k * agents + a] (100 fps):
/// beyond 30 deg in <= 1 % of frames, beyond 25 deg in <= 3 %, at the motor limit <= 0.2 s at a
/// time, no saccade above 40 deg, peak speed <= 700 deg/s, and more than `min_saccades` saccades
/// (the eyes do move). `label` names the run in the messages.
inline void check_eye_targets(const std::vector<s3gaze::pipeline::agent_frame>& frames, std::size_t agents,
                              const std::string& label, std::size_t min_saccades) {
  for (std::size_t a = 0; a < agents; ++a) {
    for (bool right : {false, true}) {
      const eye_stats s = eye_in_head_stats(frames, agents, a, right, 100.0);
      INFO(label << ", agent " << a << (right ? " right eye: " : " left eye: ") << s.str());
      REQUIRE(s.ok);
      CHECK(s.share_over_30 <= 0.01);
      CHECK(s.share_over_25 <= 0.03);
      CHECK(s.longest_at_limit_s <= 0.2);
      CHECK(s.max_saccade_deg <= 40.0);
      CHECK(s.peak_speed_deg_s <= 700.0);
      CHECK(s.saccades > min_saccades);
    }
  }
}

}  // namespace s3gaze_test
