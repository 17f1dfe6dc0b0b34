// SPDX-License-Identifier: MIT
// Valid configurations: each must compile, and the composed types must be the ones asked for.
#include <type_traits>

#include <s3gaze/pipeline/pipeline.hpp>
namespace sp = s3gaze::pipeline;
namespace ik = s3gaze::ik;
namespace motion = s3gaze::motion;

struct never_avert {
  void reset(std::uint64_t) noexcept {}
  float operator()(const float*) noexcept { return 0.f; }
};
struct sticky_machine : s3gaze::gaze::s3_state_machine {};
struct head_only_policy {
  using params_type = ik::head_policy_params;
  static ik::yaw_pitch most_probable(const ik::yaw_pitch& g, ik::gaze_kind, const params_type&) noexcept { return g; }
};
using head_only_ik = ik::head_contribution<head_only_policy>;
struct quintic : motion::minimum_jerk {};
struct still_rhythm {  // a rhythm slot without lookahead
  void reset() noexcept {}
  void step(const s3gaze::audio::feature_frame&, s3gaze::ik::head_anglesf&) noexcept {}
};
template <class Scene>
using plain_planner = sp::s3_planner<Scene>;

// The default, and a configuration derived the old way.
static_assert(sp::check_config<sp::default_config>());
struct legacy : sp::default_config {
  static constexpr std::size_t max_agents = 2;
  using aversion = never_avert;
};
static_assert(sp::check_config<legacy>());

// Every slot by name.
using all = sp::default_config::with<
    sp::slot::max_agents<3>, sp::slot::max_hotspots<4>, sp::slot::max_hotspot_keys<8>,
    sp::slot::features<sp::audio_features<>>, sp::slot::turn_tracker<s3gaze::gaze::turn_tracker<50>>,
    sp::slot::aversion<never_avert>, sp::slot::planner<plain_planner>, sp::slot::state_machine<sticky_machine>,
    sp::slot::head_ik<head_only_ik>, sp::slot::velocity_profile<quintic>, sp::slot::rhythm<still_rhythm>>;
static_assert(sp::check_config<all>());
static_assert(all::max_agents == 3 && all::max_hotspots == 4 && all::max_hotspot_keys == 8);
static_assert(std::is_same<all::aversion, never_avert>::value);
static_assert(std::is_same<all::rhythm, still_rhythm>::value);
using all_pipe = sp::pipeline<all>;
static_assert(std::is_same<all_pipe::planner_type, sp::s3_planner<all_pipe::scene_type, sticky_machine>>::value,
              "slot::state_machine rebinds the planner given before it");
static_assert(std::is_same<all_pipe::animator_type::head_ik_type, head_only_ik>::value);
static_assert(std::is_same<all_pipe::animator_type::controller_type::velocity_profile, quintic>::value);
static_assert(!all_pipe::k_rhythm_feeds_ahead);
static_assert(all_pipe::k_turn_lookahead_ticks == 50);
template class sp::pipeline<all>;  // every member function compiles with these slots

// Composing further, from a composed and from a derived configuration.
using more = all::with<sp::slot::max_agents<2>>;
static_assert(more::max_agents == 2 && std::is_same<more::aversion, never_avert>::value);
using from_legacy = sp::configure<legacy, sp::slot::rhythm<still_rhythm>>;
static_assert(from_legacy::max_agents == 2 && std::is_same<from_legacy::rhythm, still_rhythm>::value);
static_assert(sp::check_config<from_legacy>());

int main() { return 0; }
