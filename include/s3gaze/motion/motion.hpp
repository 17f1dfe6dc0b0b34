// motion/motion.hpp: all of motion/ (sub-movements, microsaccades, blinks, gestures, the gaze
// controller, rhythmic head features and controller).
#pragma once
#include "blink.hpp"
#include "gaze_controller.hpp"
#include "gesture.hpp"
#include "microsaccade.hpp"
#include "prosody_rhythm.hpp"
#include "rhythm_features.hpp"
#include "rhythmic_head.hpp"
#include "submovement.hpp"
#include "types.hpp"
