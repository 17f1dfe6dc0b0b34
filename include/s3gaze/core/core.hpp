// SPDX-License-Identifier: MIT
// core/core.hpp: all of core/.
#pragma once
#include "../config.hpp"
#include "../version.hpp"
#include "allocator.hpp"
#include "interval.hpp"
#include "math.hpp"
#include "ring_buffer.hpp"
#include "rng.hpp"
#include "span.hpp"
#include "static_vector.hpp"
#include "status.hpp"
