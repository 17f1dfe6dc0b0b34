// SPDX-License-Identifier: MIT
// net/net.hpp: the recurrent net runtime (all layers and the model).
#pragma once
#include "activations.hpp"
#include "attention.hpp"
#include "bidirectional.hpp"
#include "dense.hpp"
#include "gru.hpp"
#include "lstm.hpp"
#include "model.hpp"
#include "options.hpp"
#include "simd/arch.hpp"
#include "simd/kernels.hpp"
