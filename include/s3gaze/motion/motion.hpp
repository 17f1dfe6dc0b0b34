// SPDX-License-Identifier: MIT
// motion/motion.hpp: motion/ without the net runtime (sub-movements, microsaccades, blinks,
// gestures, the gaze controller, the rhythm feature layout, the speech cues). The
// network-based rhythmic head is motion/rhythmic_head.hpp: include it where the net runtime
// (xsimd) is available.
#pragma once
#include "blink.hpp"
#include "gaze_controller.hpp"
#include "gesture.hpp"
#include "microsaccade.hpp"
#include "rhythm_features.hpp"
#include "speech_cues.hpp"
#include "submovement.hpp"
#include "types.hpp"
