// s3gaze.hpp: the whole core library (everything except io/).
// Areas add their umbrella headers here as they land.
#pragma once
#include "core/core.hpp"
#include "gaze/gaze.hpp"
#include "ik/ik.hpp"
#include "motion/motion.hpp"
