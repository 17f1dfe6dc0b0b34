// SPDX-License-Identifier: MIT
// pipeline/embedded_config.hpp: the default pipeline sized for a microcontroller.
//
// embedded_config is default_config with the same components and the same two trained
// networks (models::aversion_v1, models::rhythm_v1, fp32 tables read in place from flash),
// sized for one or two agents (one character and its conversational partner, whose audio the
// aversion network reads):
//   max_agents 2, max_hotspots 4, max_hotspot_keys 8      (default 4 / 16 / 64)
//   features: the front end's ring sized for the pipeline's pushes (it pushes at most one hop,
//             160 samples; max_block 160 instead of 8192)
//   networks: offline block size k_chunk = 1 (only the streaming path runs; the default's 32-
//             frame offline blocks are 32 x the input width of buffers per layer), the kernels of
//             net/cortex_m_kernels.hpp (bit-identical to the scalar reference kernels; a host
//             build with S3GAZE_NET_NO_SIMD computes what the Cortex-M7 computes, up to libm)
//   animator: a gesture queue of 16 (default 64), gaze targets 16 (default 128)
// None of these capacities changes a frame: on the same input the pipeline gives the same
// frames as default_config with scalar kernels (tests/embedded/test_embedded_config.cpp). The
// memory and time figures are in docs/embedded.md (scripts/build-embedded.sh measures them).
#pragma once

#include <cstddef>

#include "../net/cortex_m_kernels.hpp"
#include "pipeline.hpp"

namespace s3gaze::pipeline {

namespace embedded {

/// Network options: streaming only (k_chunk 1), fp32 tables as generated, the register-
/// blocked mat-vec of net::cortex_m_kernels (bit-identical to scalar_kernels).
struct net_options : net::default_options {
  using storage = net::fp32;
  using kernels = net::cortex_m_kernels;
  static constexpr std::size_t k_chunk = 1;
};

/// The same layers as a generated header's model, with other options.
template <class Model, class Options>
struct rebind_options;
template <class O, std::size_t In, std::size_t Out, class... Layers, class Options>
struct rebind_options<net::basic_model<O, In, Out, Layers...>, Options> {
  using type = net::basic_model<Options, In, Out, Layers...>;
};

/// A generated weight header (its tables, read in place) whose model uses net_options.
template <class Weights, class Options = net_options>
struct weights : Weights {
  using model = typename rebind_options<typename Weights::model, Options>::type;
};
using aversion_weights = weights<models::aversion_v1>;
using rhythm_weights = weights<models::rhythm_v1>;

/// The audio front end with its input ring sized for pushes of at most one hop.
struct features_policy : audio::features_defaults {
  static constexpr int max_block = 160;
};

/// The gaze controller with smaller target and gesture queues.
struct controller_settings : motion::controller_defaults {
  static constexpr std::size_t max_queued_targets = 16;
  static constexpr std::size_t max_gestures = 16;
};

}  // namespace embedded

struct embedded_config : default_config {
  static constexpr std::size_t max_agents = 2;
  static constexpr std::size_t max_hotspots = 4;
  static constexpr std::size_t max_hotspot_keys = 8;
  using features = audio_features<embedded::features_policy>;
  using aversion = gaze::net_aversion_policy<embedded::aversion_weights>;
  using animator = s3_animator<embedded::controller_settings>;
  using rhythm = net_rhythm<embedded::rhythm_weights>;
};

}  // namespace s3gaze::pipeline
