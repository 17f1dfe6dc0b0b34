// SPDX-License-Identifier: MIT
// s3gaze.hpp: the whole core library (everything except io/, which needs files and JSON).
#pragma once
#include "core/core.hpp"
#include "audio/audio.hpp"
#include "net/net.hpp"
#include "gaze/gaze.hpp"
#include "ik/ik.hpp"
#include "motion/motion.hpp"
#include "eval/eval.hpp"
#include "pipeline/pipeline.hpp"
