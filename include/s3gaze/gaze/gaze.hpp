// SPDX-License-Identifier: MIT
// gaze/gaze.hpp: the look-at-point planner (scene, tags, aversion features and policy,
// state machine, target walk, planner).
#pragma once
#include "aversion_features.hpp"
#include "aversion_policy.hpp"
#include "planner.hpp"
#include "scene.hpp"
#include "state_machine.hpp"
#include "tags.hpp"
#include "target_walk.hpp"
