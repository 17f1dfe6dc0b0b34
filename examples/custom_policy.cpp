// SPDX-License-Identifier: MIT
// example_custom_policy: replacing parts of the full pipeline (trained aversion network,
// S3 planner, gaze controller with sub-movements, VOR, microsaccades, blinks, gestures) at
// compile time, by slot name (pipeline/contract.hpp), and checking that each swap does what
// it should against the default configuration on the same dialogue:
//   1. aversion policy   a character who never looks away       -> state 0 in every frame
//   2. state machine     p' > 0.5 each frame, no hysteresis/dwell -> the state follows p_avert
//   3. head-contribution IK: the head takes the whole gaze shift  -> eyes centred in the head
//                        once the head has arrived
// The script's tags are dropped (a <look-at> or <aversion> tag overrides any policy); the IK
// swap is run with the first character turned 40 degrees away from its partner.
//   example_custom_policy examples/data/demo/scene.json
// Exit 0 when every check holds, 1 when one fails, 2 on bad input. CTest runs it.
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

namespace sp = s3gaze::pipeline;
namespace ik = s3gaze::ik;

// 1. An aversion policy (slot `aversion`): reset(seed) and operator()(134 features) -> p_avert.
struct never_avert {
  void reset(std::uint64_t) noexcept {}
  float operator()(const float*) noexcept { return 0.f; }
};

// 2. A state machine (slot `state_machine`, inside the S3 planner): averted iff p' > 0.5 at
// this frame. force() (partner changes, mutual gaze) sets the state until the next step.
struct threshold_machine {
  void reset() noexcept { m_averted = false; }
  bool step(float p) noexcept { return m_averted = p > 0.5f; }
  void force(bool averted, float) noexcept { m_averted = averted; }
  bool averted() const noexcept { return m_averted; }
  bool m_averted = false;
};

// 3. A head-contribution IK (slot `head_ik`, inside the gaze controller): the most probable
// head angle is the gaze direction itself, with all the weight on it (w_p = 1, w_h = w_e = 0),
// so the head turns all the way and the eyes end near the centre of the head (what is left:
// vergence, the eyes' offset from the head's pivot, microsaccades, and holding the target while
// the rhythmic head moves; the eyes still lead every shift, the head follows in 0.6 s or more).
struct gaze_is_head_policy {
  using params_type = ik::head_policy_params;
  static ik::yaw_pitch most_probable(const ik::yaw_pitch& gaze, ik::gaze_kind, const params_type&) noexcept {
    return gaze;
  }
};
struct head_only_ik : ik::head_contribution<gaze_is_head_policy> {
  head_only_ik() noexcept { weights = ik::head_weights{1.0, 0.0, 0.0}; }
};

using never_config = sp::default_config::with<sp::slot::aversion<never_avert>>;
using threshold_config = sp::default_config::with<sp::slot::state_machine<threshold_machine>>;
using head_only_config = sp::default_config::with<sp::slot::head_ik<head_only_ik>>;

// Animates SCENE at 100 fps without its tags; turn_deg turns the first agent's body about the
// vertical (positive: to its left), away from its partner.
template <class Config>
bool animate_with(const char* scene, s3gaze::io::animation& out, double turn_deg = 0.0) {
  using pipe_t = sp::pipeline<Config>;
  auto job = s3gaze::io::load_pipeline_job<pipe_t>(scene);
  if (!job) {
    std::fprintf(stderr, "%s\n", job.err().message().c_str());
    return false;
  }
  job->tags.clear();
  if (turn_deg != 0.0) {
    s3gaze::vec3& f = job->scene.scene.agents[0].facing;
    const float c = static_cast<float>(std::cos(s3gaze::deg2rad(turn_deg)));
    const float s = static_cast<float>(std::sin(s3gaze::deg2rad(turn_deg)));
    f = s3gaze::vec3(c * f.x() + s * f.z(), f.y(), -s * f.x() + c * f.z());
  }
  s3gaze::io::animate_options opt;
  opt.fps = 100.0;  // one frame per planner tick: frames are the ticks, not interpolations
  auto anim = s3gaze::io::animate(*job, opt);
  if (!anim) {
    std::fprintf(stderr, "%s\n", anim.err().message().c_str());
    return false;
  }
  out = std::move(*anim);
  return true;
}

struct summary {
  std::size_t frames = 0, averted = 0, follows_p = 0, changes = 0;
};

// The first agent once its head has arrived on its partner: frames in eye contact (state 0,
// target the partner) after at least a second of it. Aversions are left out: an aversion
// target beside the turned partner can lie past the neck's reach, where any IK leaves the rest
// to the eyes. Means in degrees of |conjugate eye yaw| (both eyes' yaw in the head, averaged,
// so vergence cancels) and |head yaw|.
struct settled {
  std::size_t frames = 0;
  double eye_deg = 0.0, head_deg = 0.0;
};

settled settle(const s3gaze::io::animation& a) {
  settled s;
  const auto& fr = a.agents[0].frames;
  int partner = -1;
  for (std::size_t i = 0; i < a.target_names.size(); ++i)
    if (a.agents.size() > 1 && a.target_names[i] == a.agents[1].name) partner = static_cast<int>(i);
  std::size_t still = 0;
  for (std::size_t k = 0; k < fr.size(); ++k) {
    // on the partner (whose look-at point moves about the face with face scanning)
    still = fr[k].state == 0 && fr[k].target == partner && partner >= 0 ? still + 1 : 0;
    if (still < 100) continue;
    ++s.frames;
    s.eye_deg += std::fabs(0.5 * (fr[k].eye_left[1] + fr[k].eye_right[1]));
    s.head_deg += std::fabs(fr[k].head[1]);
  }
  const double deg = 180.0 / 3.14159265358979323846;
  if (s.frames) {
    s.eye_deg *= deg / static_cast<double>(s.frames);
    s.head_deg *= deg / static_cast<double>(s.frames);
  }
  return s;
}

summary summarise(const s3gaze::io::animation& a) {
  summary s;
  for (const auto& track : a.agents) {
    for (std::size_t k = 0; k < track.frames.size(); ++k) {
      const sp::agent_frame& f = track.frames[k];
      ++s.frames;
      s.averted += f.state != 0;
      s.follows_p += (f.state != 0) == (f.p_avert > 0.5f);
      if (k > 0 && f.state != track.frames[k - 1].state) ++s.changes;
    }
  }
  return s;
}

int failures = 0;
void check(bool ok, const char* what) {
  std::printf("  %s  %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) ++failures;
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: example_custom_policy SCENE.json\n");
    return 2;
  }
  // The IK swap is seen best on a character turned 40 degrees away from its partner: its gaze
  // at the partner needs a 40-degree turn that the default IK shares between head and eyes.
  s3gaze::io::animation base, never, threshold, turned, turned_head_only;
  if (!animate_with<sp::default_config>(argv[1], base) || !animate_with<never_config>(argv[1], never) ||
      !animate_with<threshold_config>(argv[1], threshold) ||
      !animate_with<sp::default_config>(argv[1], turned, 40.0) ||
      !animate_with<head_only_config>(argv[1], turned_head_only, 40.0))
    return 2;
  const summary b = summarise(base), n = summarise(never), t = summarise(threshold);
  auto show = [](const char* name, const summary& s) {
    std::printf("%-10s frames %zu  averted %5.1f%%  state == (p_avert > 0.5) %5.1f%%  state changes %zu\n", name,
                s.frames, 100.0 * s.averted / s.frames, 100.0 * s.follows_p / s.frames, s.changes);
  };
  show("default", b);
  show("never", n);
  show("threshold", t);
  const settled d = settle(turned), h = settle(turned_head_only);
  std::printf("turned 40 deg, head arrived on the partner (%zu / %zu frames): default IK mean |eye yaw| %5.2f deg, |head yaw| %5.2f "
              "deg; head_only_ik %5.2f deg, %5.2f deg\n",
              d.frames, h.frames, d.eye_deg, d.head_deg, h.eye_deg, h.head_deg);
  check(b.frames > 0 && b.frames == n.frames && b.frames == t.frames, "every configuration animates the same frames");
  check(b.averted > 0, "the default looks away at times (so the swaps below have something to change)");
  check(n.averted == 0, "never_avert: state 0 (focus) in every frame");
  check(t.follows_p >= t.frames - t.frames / 100,
        "threshold_machine: the state is p_avert > 0.5 in at least 99% of the frames (forced frames aside)");
  check(t.changes > b.changes, "threshold_machine: more state changes than the default's dwell/hysteresis machine");
  check(d.frames >= 500 && h.frames >= 500, "both turned runs hold eye contact for long stretches (settled frames "
                                           "for at least 5 s, so the next checks have data)");
  check(d.eye_deg > 10.0, "default IK: the eyes take a good part of the 40-degree turn (over 10 degrees)");
  check(h.eye_deg < 3.0, "head_only_ik: the eyes are centred in the head once it has arrived (under 3 degrees)");
  check(h.head_deg > d.head_deg + 10.0, "head_only_ik: the head turns over 10 degrees further than with the default");
  return failures == 0 ? 0 : 1;
}
