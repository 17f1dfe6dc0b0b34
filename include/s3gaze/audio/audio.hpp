// SPDX-License-Identifier: MIT
// audio/audio.hpp: the audio front end (features, pitch, voice activity, resampling).
#pragma once

#include "dsp.hpp"
#include "features.hpp"
#include "fft.hpp"
#include "pitch.hpp"
#include "resample.hpp"
#include "vad.hpp"
