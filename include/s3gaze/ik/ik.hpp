// SPDX-License-Identifier: MIT
// ik/ik.hpp: all of ik/ (angle conventions, limits, eye angles, head contribution).
#pragma once
#include "angles.hpp"
#include "eye_angles.hpp"
#include "head_contribution.hpp"
#include "limits.hpp"
