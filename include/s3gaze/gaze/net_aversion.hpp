// SPDX-License-Identifier: MIT
// gaze/net_aversion.hpp: a trained aversion network as the planner's aversion policy.
//
// net_aversion_policy<Weights> runs the network of a generated weight header (models/tools/
// export_weights.py; e.g. s3gaze::models::aversion_v1, the default model) on the 134-value
// feature vector of gaze/aversion_features.hpp, one call per 100 Hz frame, and returns its
// sigmoid output as p_avert. The weights are read in place (no copy); the recurrent state
// lives in the object, so use one instance per agent. The input normalisation baked into the
// header is applied by net::model. A non-finite output (impossible with finite inputs and
// sane weights) is returned as 0 (focus). reset() clears the recurrent state; the seed is
// unused (the network is deterministic). noexcept, allocation-free.
#pragma once

#include <cstdint>

#include "aversion_features.hpp"

namespace s3gaze::gaze {

template <class Weights>
class net_aversion_policy {
 public:
  using weights = Weights;
  using model_type = typename Weights::model;
  static_assert(Weights::k_input_size == k_aversion_feature_count, "the aversion network takes 134 inputs");
  static_assert(Weights::k_output_size == 1, "the aversion network outputs p_avert");
  static_assert(model_type::k_latency == 0, "an aversion policy must answer in the frame it is given");

  net_aversion_policy() noexcept { m_net.template bind<Weights>(); }

  void reset(std::uint64_t /*seed*/) noexcept { m_net.reset(); }

  float operator()(const float* features) noexcept {
    float y = 0.f;
    if (!m_net.forward(features, &y)) return 0.f;
    return (y >= 0.f && y <= 1.f) ? y : 0.f;
  }

  model_type& net() noexcept { return m_net; }

 private:
  model_type m_net;
};

}  // namespace s3gaze::gaze
