// SPDX-License-Identifier: MIT
// embedded/sizes_cm7.cpp: sizeof of the pipeline and of each per-agent member, for
// default_config and embedded_config, as compiled for the Cortex-M7 (compiled only: one
// zero-filled array per type, whose symbol sizes scripts/build-embedded.sh prints with PROFILE=1).
#include <s3gaze/pipeline/embedded_config.hpp>

namespace {
using PE = s3gaze::pipeline::pipeline<s3gaze::pipeline::embedded_config>;
using PD = s3gaze::pipeline::pipeline<s3gaze::pipeline::default_config>;
template <class P>
using delay_line = s3gaze::ring_buffer<typename P::feature_frame, P::k_delay_ticks>;
}  // namespace

#define S3GAZE_SIZE(name, ...)           \
  extern "C" {                           \
  extern char name[sizeof(__VA_ARGS__)]; \
  char name[sizeof(__VA_ARGS__)];        \
  }
S3GAZE_SIZE(size_default_pipeline, PD)
S3GAZE_SIZE(size_default_scene, PD::scene_type)
S3GAZE_SIZE(size_default_planner, PD::planner_type)
S3GAZE_SIZE(size_default_features, PD::features_type)
S3GAZE_SIZE(size_default_delay_line, delay_line<PD>)
S3GAZE_SIZE(size_default_turn_tracker, PD::turn_tracker_type)
S3GAZE_SIZE(size_default_aversion, PD::aversion_type)
S3GAZE_SIZE(size_default_rhythm, PD::rhythm_type)
S3GAZE_SIZE(size_default_animator, PD::animator_type)
S3GAZE_SIZE(size_default_backchannel_params, s3gaze::pipeline::listener_backchannel)
S3GAZE_SIZE(size_default_backchannel_state, s3gaze::motion::listener_nods)
S3GAZE_SIZE(size_embedded_pipeline, PE)
S3GAZE_SIZE(size_embedded_scene, PE::scene_type)
S3GAZE_SIZE(size_embedded_planner, PE::planner_type)
S3GAZE_SIZE(size_embedded_features, PE::features_type)
S3GAZE_SIZE(size_embedded_delay_line, delay_line<PE>)
S3GAZE_SIZE(size_embedded_turn_tracker, PE::turn_tracker_type)
S3GAZE_SIZE(size_embedded_aversion, PE::aversion_type)
S3GAZE_SIZE(size_embedded_rhythm, PE::rhythm_type)
S3GAZE_SIZE(size_embedded_animator, PE::animator_type)
