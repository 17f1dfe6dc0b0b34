// SPDX-License-Identifier: MIT
// eval/eval.hpp: data preparation (annotate, rhythm extraction) and evaluation (metrics,
// baselines) of the S3 paper's Sections 4 and 6.
#pragma once
#include "annotate.hpp"
#include "dtw.hpp"
#include "fixation.hpp"
#include "gmm.hpp"
#include "metrics.hpp"
#include "rhythm.hpp"
#include "track.hpp"
