// SPDX-License-Identifier: MIT
// gaze/aversion_policy.hpp: where p_avert comes from.
//
// An aversion policy maps the 134-value feature vector of one agent and frame
// (gaze/aversion_features.hpp) to p_avert in [0, 1]; it is stateful (a recurrent network keeps
// its hidden state) and there is one instance per agent. Its interface is the pipeline's
// `aversion` slot (pipeline/contract.hpp). The trained one is gaze::net_aversion_policy
// (gaze/net_aversion.hpp, default model models::aversion_v1).
#pragma once

#include "aversion_features.hpp"
#include "net_aversion.hpp"
