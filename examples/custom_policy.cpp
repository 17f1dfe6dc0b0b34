// example_custom_policy: replacing parts of the full pipeline (trained aversion network,
// S3 planner, gaze controller with sub-movements, VOR, microsaccades, blinks, gestures) at
// compile time, by slot name (pipeline/contract.hpp), and checking that each swap does what
// it should against the default configuration on the same dialogue:
//   1. aversion policy   a character who never looks away       -> state 0 in every frame
//   2. state machine     p' > 0.5 each frame, no hysteresis/dwell -> the state follows p_avert
//   3. head-contribution IK: the head takes the whole gaze shift  -> eyes centred in the head
// The script's tags are dropped (a <look-at> or <aversion> tag overrides any policy).
//   example_custom_policy examples/data/demo/scene.json
// Exit 0 when every check holds, 1 when one fails, 2 on bad input. CTest runs it.
#include <cmath>
#include <cstdio>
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
// so the head turns all the way and the eyes stay near the centre of the head.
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

template <class Config>
bool animate(const char* scene, s3gaze::io::animation& out) {
  using pipe_t = sp::pipeline<Config>;
  auto job = s3gaze::io::load_pipeline_job<pipe_t>(scene);
  if (!job) {
    std::fprintf(stderr, "%s\n", job.err().message().c_str());
    return false;
  }
  job->tags.clear();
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
  double eye_deg = 0.0, head_deg = 0.0;  // mean |eye-in-head| and |head| angle, degrees
};

summary summarise(const s3gaze::io::animation& a) {
  summary s;
  double eye = 0.0, head = 0.0;
  for (const auto& track : a.agents) {
    for (std::size_t k = 0; k < track.frames.size(); ++k) {
      const sp::agent_frame& f = track.frames[k];
      ++s.frames;
      s.averted += f.state != 0;
      s.follows_p += (f.state != 0) == (f.p_avert > 0.5f);
      if (k > 0 && f.state != track.frames[k - 1].state) ++s.changes;
      eye += std::hypot(f.eye_left[0], f.eye_left[1]);
      head += std::hypot(f.head[0], f.head[1]);
    }
  }
  const double deg = 180.0 / 3.14159265358979323846;
  s.eye_deg = s.frames ? eye / s.frames * deg : 0.0;
  s.head_deg = s.frames ? head / s.frames * deg : 0.0;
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
  s3gaze::io::animation base, never, threshold, head_only;
  if (!animate<sp::default_config>(argv[1], base) || !animate<never_config>(argv[1], never) ||
      !animate<threshold_config>(argv[1], threshold) || !animate<head_only_config>(argv[1], head_only))
    return 2;
  const summary b = summarise(base), n = summarise(never), t = summarise(threshold), h = summarise(head_only);
  auto show = [](const char* name, const summary& s) {
    std::printf("%-10s frames %zu  averted %5.1f%%  state == (p_avert > 0.5) %5.1f%%  state changes %zu  "
                "mean |eye| %5.2f deg  mean |head| %5.2f deg\n",
                name, s.frames, 100.0 * s.averted / s.frames, 100.0 * s.follows_p / s.frames, s.changes, s.eye_deg,
                s.head_deg);
  };
  show("default", b);
  show("never", n);
  show("threshold", t);
  show("head-only", h);
  check(b.frames > 0 && b.frames == n.frames && b.frames == t.frames && b.frames == h.frames,
        "every configuration animates the same frames");
  check(b.averted > 0, "the default looks away at times (so the swaps below have something to change)");
  check(n.averted == 0, "never_avert: state 0 (focus) in every frame");
  check(t.follows_p >= t.frames - t.frames / 100,
        "threshold_machine: the state is p_avert > 0.5 in at least 99% of the frames (forced frames aside)");
  check(t.changes > b.changes, "threshold_machine: more state changes than the default's dwell/hysteresis machine");
  check(h.eye_deg < 0.5 * b.eye_deg, "head_only_ik: mean eye-in-head angle under half the default's");
  check(h.head_deg > b.head_deg, "head_only_ik: the head turns more than with the default IK");
  return failures == 0 ? 0 : 1;
}
