// SPDX-License-Identifier: MIT
// Hashes of the rng's output for seed 20240722, recorded on x86-64 (g++ 12, libstdc++).
// The aarch64 build (qemu-aarch64 in CI) must reproduce them bit for bit.
#pragma once
#define S3GAZE_RNG_H_U64 8619452098911482818ull
#define S3GAZE_RNG_H_UNI 8497797194456204986ull
#define S3GAZE_RNG_H_NORM 2740418612148141755ull
#define S3GAZE_RNG_H_GAMMA 3884850254840714532ull
#define S3GAZE_RNG_H_LOGN 4982398960845510378ull
#define S3GAZE_RNG_H_CAT 16784085537806529317ull
#define S3GAZE_RNG_H_SG 8861950868513049605ull
