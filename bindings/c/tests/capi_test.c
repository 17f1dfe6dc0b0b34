// SPDX-License-Identifier: MIT
/* capi_test_c SCENE REFERENCE.bin WORKDIR NOSCAN_REFERENCE.bin: the C API from a strict C99 program.
 *
 *  1. ABI version; offline frames (library-owned and caller-provided) byte-identical to the C++
 *     pipeline's (REFERENCE.bin, written by capi_reference with seed 7 at 30 fps).
 *  2. Streaming: the scene's two WAVs pushed per agent in different block sizes (one agent as
 *     int16, the other as float32, one running ahead of the other), frames pulled in between:
 *     byte-identical to the reference.
 *  3. A session from plain structs with a moving hotspot, audio declared at 48 kHz: streamed
 *     (resampled inside) equals offline s3gaze_animate on the same 48 kHz tracks.
 *  4. Stall rules: WAIT refuses with S3GAZE_ERR_QUEUE_FULL; SILENCE fills the late agent.
 *  5. Errors: codes and messages naming the file and the place; nothing aborts.
 *  6. Export: WORKDIR/capi_7.json (CTest compares it with the tool's JSON).
 *  7. A scene that changes while live: an agent's poses and a hotspot's keys given through
 *     s3gaze_set_agent_pose / s3gaze_set_hotspot while streaming give the frames of the same
 *     keys in the scene JSON (s3gaze_animate), byte for byte; their error codes.
 *  8. A scene from JSON text loads its media as the same scene from a file does (one loader,
 *     io::load_pipeline_job): a script on per-agent audio without transcripts (placed on each
 *     agent's voice activity) gives the same frames either way.
 *  9. s3gaze_options.face_scan (minor ABI 3): 0 gives the C++ pipeline's frames without face
 *     scanning (NOSCAN_REFERENCE.bin, capi_reference --no-face-scan), focus on the partner
 *     holds its eye midpoint; WORKDIR/capi_7_noscan.json (CTest compares it with the tool's
 *     --no-face-scan JSON). An old caller's 96-byte struct (minor 2, struct_size 96, in a
 *     96-byte allocation) still works and gets the default: face scanning, the reference.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "s3gaze.h"

static int g_failures = 0;
#define CHECK(cond)                                                                   \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      fprintf(stderr, "%s:%d: CHECK failed: %s (last error: %s)\n", __FILE__, __LINE__, #cond, \
              s3gaze_last_error());                                                   \
      ++g_failures;                                                                   \
    }                                                                                 \
  } while (0)
#define REQUIRE(cond)                                                                 \
  do {                                                                                \
    const int required_ok_ = (cond) ? 1 : 0; /* evaluated once */                     \
    CHECK(required_ok_);                                                              \
    if (!required_ok_) return;                                                        \
  } while (0)

static s3gaze_frame* read_reference(const char* path, size_t* count) {
  FILE* f = fopen(path, "rb");
  long bytes;
  s3gaze_frame* p;
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  bytes = ftell(f);
  fseek(f, 0, SEEK_SET);
  p = (s3gaze_frame*)malloc((size_t)bytes + 1);
  *count = fread(p, sizeof(s3gaze_frame), (size_t)bytes / sizeof(s3gaze_frame), f);
  fclose(f);
  return p;
}

static size_t first_difference(const s3gaze_frame* a, const s3gaze_frame* b, size_t n) {
  size_t i;
  for (i = 0; i < n; ++i)
    if (memcmp(a + i, b + i, sizeof *a) != 0) return i;
  return n;
}

static s3gaze_frame* g_ref = NULL;
static size_t g_ref_n = 0; /* entries (frames * agents) */

static void test_offline(const char* scene, const char* workdir) {
  s3gaze_options o;
  s3gaze_session* s = NULL;
  const s3gaze_frame* owned = NULL;
  s3gaze_frame* mine;
  size_t n = 0, frames = 0, cap;
  char path[1024];
  CHECK(s3gaze_abi_version() == S3GAZE_ABI_VERSION);
  CHECK(strlen(s3gaze_version()) > 0);
  s3gaze_options_init(&o);
  o.seed = 7;
  o.fps = 30;
  REQUIRE(s3gaze_session_open(scene, &o, &s) == S3GAZE_OK);
  REQUIRE(s3gaze_agent_count(s) == 2);
  CHECK(strcmp(s3gaze_agent_name(s, 0), "alice") == 0);
  CHECK(s3gaze_agent_name(s, 2) == NULL);
  CHECK(s3gaze_target_count(s) >= 2);
  REQUIRE(s3gaze_animate(s, NULL, NULL, 0, &frames) == S3GAZE_OK);
  REQUIRE(s3gaze_frames(s, &owned, &n) == S3GAZE_OK);
  CHECK(n == frames);
  printf("offline: %lu frames; reference %lu entries\n", (unsigned long)n, (unsigned long)g_ref_n);
  REQUIRE(n * 2 == g_ref_n && n > 800);
  CHECK(first_difference(owned, g_ref, g_ref_n) == g_ref_n);
  /* lids (minor ABI 2): each eye's lid follows its pitch (closure = 1.0 x pitch / 50 deg down,
   * 0.8 x pitch / 50 deg up, without a blink) and a blink closes it */
  CHECK(s3gaze_abi_minor() >= 2u);
  {
    size_t i, down = 0, up = 0, closed = 0;
    const double k = 180.0 / 3.14159265358979323846;
    for (i = 0; i < 2 * n; ++i) {
      float lids[2];
      int e;
      REQUIRE(s3gaze_frame_lids(&owned[i], lids) == S3GAZE_OK);
      for (e = 0; e < 2; ++e) {
        const double p = (e ? owned[i].eye_right[0] : owned[i].eye_left[0]) * k;
        const double g = p >= 0 ? (p / 50.0 > 1 ? 1 : p / 50.0) : (0.8 * p / 50.0 < -0.56 ? -0.56 : 0.8 * p / 50.0);
        const double b = owned[i].blink < 0 ? 0 : owned[i].blink > 1 ? 1 : owned[i].blink;
        CHECK(fabs(lids[e] - (g + (1 - g) * b)) < 1e-5);
        if (p > 10 && b == 0) down += lids[e] > 0.19f;
        if (p < -10 && b == 0) up += lids[e] < -0.15f;
        if (b > 0.999) closed += lids[e] > 0.999f;
      }
    }
    printf("offline: lids lowered by down gaze in %lu eye frames, raised in %lu, closed by blinks in %lu\n",
           (unsigned long)down, (unsigned long)up, (unsigned long)closed);
    CHECK(s3gaze_frame_lids(NULL, NULL) == S3GAZE_ERR_INVALID_ARGUMENT);
    CHECK(strstr(s3gaze_last_error(), "s3gaze_frame_lids") != NULL);
  }
  /* caller-provided array; too small first */
  cap = s3gaze_frame_count_for(s, s3gaze_media_samples(s), 16000);
  CHECK(cap == n);
  mine = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * cap * 2);
  CHECK(s3gaze_animate(s, NULL, mine, cap - 1, &frames) == S3GAZE_ERR_CAPACITY);
  CHECK(strstr(s3gaze_last_error(), "needed") != NULL);
  REQUIRE(s3gaze_animate(s, NULL, mine, cap, &frames) == S3GAZE_OK);
  CHECK(frames == n);
  CHECK(first_difference(mine, g_ref, g_ref_n) == g_ref_n);
  /* export for the CTest comparison with the tool */
  sprintf(path, "%s/capi_7.json", workdir);
  CHECK(s3gaze_export(s, mine, frames, path, NULL) == S3GAZE_OK);
  sprintf(path, "%s/capi_7.bvh", workdir);
  CHECK(s3gaze_export(s, mine, frames, path, "bvh") == S3GAZE_OK);
  sprintf(path, "%s/capi_7.xyz", workdir);
  CHECK(s3gaze_export(s, mine, frames, path, NULL) != S3GAZE_OK);
  CHECK(strstr(s3gaze_last_error(), "capi_7.xyz") != NULL);
  free(mine);
  s3gaze_session_close(s);
}

/* Streams tracks[a] (16 kHz floats) with per-agent block sizes; agent 0 as int16. */
static size_t stream_all(s3gaze_session* s, float* const* tracks, size_t samples, const int32_t* rates,
                         const size_t* blocks, s3gaze_frame* out, size_t out_cap) {
  size_t pos[2] = {0, 0}, got = 0, k;
  int16_t* i16 = (int16_t*)malloc(sizeof(int16_t) * 8192);
  int busy = 1;
  while (busy) {
    size_t a;
    busy = 0;
    for (a = 0; a < 2; ++a) {
      size_t m = blocks[a];
      int st;
      if (pos[a] >= samples) continue;
      busy = 1;
      if (m > samples - pos[a]) m = samples - pos[a];
      if (a == 0) {
        size_t i;
        for (i = 0; i < m; ++i) {
          const double v = floor((double)tracks[0][pos[0] + i] * 32768.0 + 0.5);
          i16[i] = (int16_t)(v > 32767 ? 32767 : v < -32768 ? -32768 : v);
        }
        st = s3gaze_push_i16(s, 0, i16, m, rates[0]);
      } else {
        st = s3gaze_push_f32(s, 1, tracks[1] + pos[1], m, rates[1]);
      }
      if (st == S3GAZE_ERR_QUEUE_FULL) continue; /* the other agent must catch up */
      if (st != S3GAZE_OK) {
        fprintf(stderr, "push failed: %s\n", s3gaze_last_error());
        free(i16);
        return 0;
      }
      pos[a] += m;
      /* pull now and then */
      if (s3gaze_pull(s, out + got * 2, out_cap - got, &k) != S3GAZE_OK) {
        free(i16);
        return 0;
      }
      got += k;
    }
  }
  free(i16);
  while (s3gaze_stream_finish(s) == S3GAZE_ERR_QUEUE_FULL) {
    if (s3gaze_pull(s, out + got * 2, out_cap - got, &k) != S3GAZE_OK) return 0;
    got += k;
  }
  do {
    if (s3gaze_pull(s, out + got * 2, out_cap - got, &k) != S3GAZE_OK) return 0;
    got += k;
  } while (k > 0);
  return got;
}

static void test_streaming(const char* scene) {
  s3gaze_options o;
  s3gaze_session* s = NULL;
  float* tr[2] = {NULL, NULL};
  size_t n[2] = {0, 0}, got, k;
  int32_t rate[2] = {0, 0};
  s3gaze_frame* out;
  const size_t blocks[2] = {441, 1000};
  char path[1024];
  const char* slash = strrchr(scene, '/');
  int a;
  s3gaze_stream_stats stats;
  for (a = 0; a < 2; ++a) {
    sprintf(path, "%.*s/%s.wav", (int)(slash ? slash - scene : 1), slash ? scene : ".", a == 0 ? "alice" : "bob");
    REQUIRE(s3gaze_read_wav(path, &tr[a], &n[a], &rate[a]) == S3GAZE_OK);
    CHECK(rate[a] == 16000);
  }
  REQUIRE(n[0] == n[1]);
  s3gaze_options_init(&o);
  o.seed = 7;
  o.fps = 30;
  REQUIRE(s3gaze_session_open(scene, &o, &s) == S3GAZE_OK);
  out = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * (g_ref_n + 64));
  got = stream_all(s, tr, n[0], rate, blocks, out, g_ref_n / 2 + 32);
  printf("streamed: %lu frames\n", (unsigned long)got);
  CHECK(got * 2 == g_ref_n);
  CHECK(first_difference(out, g_ref, g_ref_n) == g_ref_n);
  CHECK(s3gaze_stream_get_stats(s, &stats) == S3GAZE_OK);
  CHECK(stats.samples_in[0] == n[0] && stats.samples_in[1] == n[1] && stats.silence_filled[0] == 0);
  /* after finish: pushes refused until reset */
  CHECK(s3gaze_push_f32(s, 0, tr[0], 160, 16000) == S3GAZE_ERR_STATE);
  CHECK(s3gaze_stream_reset(s) == S3GAZE_OK);
  CHECK(s3gaze_push_f32(s, 0, tr[0], 160, 16000) == S3GAZE_OK);
  /* bad calls: codes and messages */
  CHECK(s3gaze_push_f32(s, 5, tr[0], 160, 16000) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(strstr(s3gaze_last_error(), "agent 5") != NULL);
  CHECK(s3gaze_push_f32(s, 0, tr[0], 160, 44100) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(strstr(s3gaze_last_error(), "44100") != NULL);
  {
    float bad[4] = {0.f, 0.f, 0.f, 0.f};
    bad[2] = (float)HUGE_VAL;
    CHECK(s3gaze_push_f32(s, 0, bad, 4, 16000) == S3GAZE_ERR_NON_FINITE);
    CHECK(strstr(s3gaze_last_error(), "sample 2") != NULL);
  }
  {
    s3gaze_tag t;
    memset(&t, 0, sizeof t);
    t.kind = S3GAZE_TAG_NOD;
    t.agent = 0;
    t.target_hotspot = t.target_agent = -1;
    t.start_s = t.end_s = 20.0;
    CHECK(s3gaze_push_tag(s, &t) == S3GAZE_OK);
    t.start_s = t.end_s = -5.0;
    CHECK(s3gaze_push_tag(s, &t) == S3GAZE_ERR_OUT_OF_RANGE);
    t.kind = 99;
    CHECK(s3gaze_push_tag(s, &t) == S3GAZE_ERR_INVALID_ARGUMENT);
  }
  CHECK(s3gaze_push_word(s, 1, 30.0, 30.2, 1) == S3GAZE_OK);
  CHECK(s3gaze_push_word(s, 1, 29.0, 29.2, 1) == S3GAZE_ERR_OUT_OF_RANGE);
  CHECK(s3gaze_pull(s, out, 4, &k) == S3GAZE_OK);
  s3gaze_session_close(s);
  free(out);
  s3gaze_free(tr[0]);
  s3gaze_free(tr[1]);
}

static void test_structs_resampled(void) {
  s3gaze_agent_desc ag[2];
  s3gaze_hotspot_key keys[3];
  s3gaze_hotspot_desc hs;
  s3gaze_options o;
  s3gaze_session* s = NULL;
  const size_t samples = 48000 * 6;
  float* tr[2];
  s3gaze_audio au;
  const void* ptr[2];
  s3gaze_frame *off, *str;
  size_t nf = 0, got;
  const int32_t rates[2] = {48000, 48000};
  const size_t blocks[2] = {480, 1777};
  size_t i;
  int a;
  memset(ag, 0, sizeof ag);
  ag[0].name = "ann";
  ag[0].position[0] = -0.5f; ag[0].position[1] = 1.6f;
  ag[0].facing[0] = 1.f;
  ag[0].partner = 1;
  ag[0].aversion_frequency = ag[0].aversion_amplitude = 1.f;
  ag[1] = ag[0];
  ag[1].name = "ben";
  ag[1].position[0] = 0.5f;
  ag[1].facing[0] = -1.f;
  ag[1].partner = 0;
  for (i = 0; i < 3; ++i) {
    keys[i].t = 2.0 * (double)i;
    keys[i].position[0] = -1.f + (float)i;
    keys[i].position[1] = 1.8f;
    keys[i].position[2] = 2.f;
    keys[i].salience = 0.7f;
  }
  hs.name = "bird";
  hs.keys = keys;
  hs.key_count = 3;
  s3gaze_options_init(&o);
  o.seed = 3;
  o.fps = 60;
  o.sample_rate[0] = o.sample_rate[1] = 48000;
  REQUIRE(s3gaze_session_from_structs(ag, 2, &hs, 1, &o, &s) == S3GAZE_OK);
  CHECK(s3gaze_target_count(s) == 3 && strcmp(s3gaze_target_name(s, 2), "bird") == 0);
  for (a = 0; a < 2; ++a) {
    tr[a] = (float*)malloc(sizeof(float) * samples);
    for (i = 0; i < samples; ++i) {
      /* alternating turns of a buzzy vowel-like tone */
      const double t = (double)i / 48000.0;
      const int on = ((int)(t / 1.5) % 2) == a;
      tr[a][i] = on ? (float)(0.3 * sin(2 * 3.14159265 * 140 * t) * (0.6 + 0.4 * sin(2 * 3.14159265 * 4 * t))) : 0.f;
    }
    ptr[a] = tr[a];
  }
  au.tracks = ptr;
  au.samples = samples;
  au.sample_rate = 48000;
  au.sample_format = S3GAZE_SAMPLES_F32;
  nf = s3gaze_frame_count_for(s, samples, 48000);
  off = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * 2 * (nf + 8));
  str = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * 2 * (nf + 8));
  REQUIRE(s3gaze_animate(s, &au, off, nf, &nf) == S3GAZE_OK);
  CHECK(nf == 360);
  /* the streamed path: agent 0 is pushed as int16 by stream_all, so quantise it offline too */
  for (i = 0; i < samples; ++i) {
    const double v = floor((double)tr[0][i] * 32768.0 + 0.5);
    tr[0][i] = (float)(v / 32768.0);
  }
  REQUIRE(s3gaze_animate(s, &au, off, nf, &nf) == S3GAZE_OK);
  got = stream_all(s, tr, samples, rates, blocks, str, nf + 8);
  printf("structs at 48 kHz: offline %lu frames, streamed %lu\n", (unsigned long)nf, (unsigned long)got);
  CHECK(got == nf);
  CHECK(first_difference(off, str, 2 * nf) == 2 * nf);
  {
    int moved = 0, bird = 0;
    for (i = 1; i < 2 * nf; ++i) {
      moved += fabs(off[i].head[1] - off[i - 1].head[1]) > 1e-6;
      bird += off[i].target == 2;
    }
    CHECK(moved > 50);
    printf("structs: head yaw changes on %d entries, looks at the bird on %d\n", moved, bird);
  }
  /* bad structs */
  ag[1].name = "ann";
  {
    s3gaze_session* s1 = NULL;
    CHECK(s3gaze_session_from_structs(ag, 2, &hs, 1, &o, &s1) == S3GAZE_ERR_INVALID_ARGUMENT);
    CHECK(s1 == NULL);
  }
  CHECK(strstr(s3gaze_last_error(), "used twice") != NULL);
  ag[1].name = "ben";
  keys[1].salience = 2.f;
  {
    s3gaze_session* s2 = NULL;
    CHECK(s3gaze_session_from_structs(ag, 2, &hs, 1, &o, &s2) == S3GAZE_ERR_OUT_OF_RANGE);
    CHECK(strstr(s3gaze_last_error(), "bird") != NULL && strstr(s3gaze_last_error(), "key 1") != NULL);
    CHECK(s2 == NULL);
  }
  s3gaze_session_close(s);
  free(off);
  free(str);
  free(tr[0]);
  free(tr[1]);
}

static void test_stall_rules(void) {
  s3gaze_agent_desc ag[2];
  s3gaze_options o;
  s3gaze_session* s = NULL;
  float block[1600];
  size_t i, k, pushed = 0;
  int st = S3GAZE_OK;
  s3gaze_stream_stats stats;
  s3gaze_frame fr[64];
  memset(ag, 0, sizeof ag);
  ag[0].name = "a";
  ag[0].facing[2] = 1.f;
  ag[0].position[1] = 1.6f;
  ag[0].partner = -1;
  ag[0].aversion_frequency = ag[0].aversion_amplitude = 1.f;
  ag[1] = ag[0];
  ag[1].name = "b";
  ag[1].position[2] = 1.5f;
  ag[1].facing[2] = -1.f;
  for (i = 0; i < 1600; ++i) block[i] = (float)(0.1 * sin((double)i * 0.05));
  /* WAIT: only agent 0 pushes; its queue (2 s) fills, then QUEUE_FULL, nothing consumed. */
  s3gaze_options_init(&o);
  o.queue_seconds = 2.0;
  REQUIRE(s3gaze_session_from_structs(ag, 2, NULL, 0, &o, &s) == S3GAZE_OK);
  for (i = 0; i < 40 && st == S3GAZE_OK; ++i) {
    st = s3gaze_push_f32(s, 0, block, 1600, 16000);
    if (st == S3GAZE_OK) pushed += 1600;
  }
  CHECK(st == S3GAZE_ERR_QUEUE_FULL);
  CHECK(strstr(s3gaze_last_error(), "agent 0") != NULL);
  CHECK(pushed >= 32000 && pushed <= 32000 + 4096 + 1600);
  CHECK(s3gaze_frames_ready(s) == 0);
  /* agent 1 catches up: frames come */
  for (i = 0; i * 1600 < pushed; ++i) CHECK(s3gaze_push_f32(s, 1, block, 1600, 16000) == S3GAZE_OK);
  CHECK(s3gaze_frames_ready(s) > 0);
  s3gaze_session_close(s);
  /* SILENCE: agent 1 never pushes; after 0.25 s of lag it is assumed silent. */
  o.stall_rule = S3GAZE_STALL_SILENCE;
  o.max_lag_seconds = 0.25;
  REQUIRE(s3gaze_session_from_structs(ag, 2, NULL, 0, &o, &s) == S3GAZE_OK);
  for (i = 0; i < 40; ++i) {
    CHECK(s3gaze_push_f32(s, 0, block, 1600, 16000) == S3GAZE_OK);
    while (s3gaze_pull(s, fr, 32, &k) == S3GAZE_OK && k > 0) {
    }
  }
  CHECK(s3gaze_stream_get_stats(s, &stats) == S3GAZE_OK);
  CHECK(stats.silence_filled[1] == 40 * 1600 - 4000);
  CHECK(stats.samples_processed == 40 * 1600 - 4000);
  /* late audio of agent 1 for the filled stretch is dropped */
  CHECK(s3gaze_push_f32(s, 1, block, 1600, 16000) == S3GAZE_OK);
  CHECK(s3gaze_stream_get_stats(s, &stats) == S3GAZE_OK);
  CHECK(stats.samples_dropped[1] == 1600);
  printf("stall: WAIT refused after %lu samples; SILENCE filled %lu, dropped %lu\n", (unsigned long)pushed,
         (unsigned long)stats.silence_filled[1], (unsigned long)stats.samples_dropped[1]);
  s3gaze_session_close(s);
}

static void test_errors(const char* workdir) {
  s3gaze_session* s = (s3gaze_session*)&g_failures; /* must be overwritten with NULL */
  s3gaze_options o;
  const char* bad_json = "{\n  \"agents\": [\n    {\"name\": \"x\", \"position\": [0, 1.6, oops]}\n  ]\n}";
  const char* bad_field = "{\"agents\": [{\"name\": \"x\", \"position\": [0, 1.6]}]}";
  char path[1024];
  s3gaze_options_init(&o);
  CHECK(s3gaze_session_open("/nonexistent/scene.json", &o, &s) == S3GAZE_ERR_IO);
  CHECK(s == NULL);
  CHECK(strstr(s3gaze_last_error(), "/nonexistent/scene.json") != NULL);
  CHECK(s3gaze_session_from_json(bad_json, workdir, "inline.json", &o, &s) == S3GAZE_ERR_BAD_INPUT);
  CHECK(strstr(s3gaze_last_error(), "inline.json") != NULL && strstr(s3gaze_last_error(), "line 3") != NULL);
  printf("bad json: %s\n", s3gaze_last_error());
  CHECK(s3gaze_session_from_json(bad_field, NULL, NULL, &o, &s) == S3GAZE_ERR_BAD_INPUT);
  CHECK(strstr(s3gaze_last_error(), "/agents/0/position") != NULL);
  printf("bad field: %s\n", s3gaze_last_error());
  /* a scene whose WAV is missing: the message names the WAV */
  CHECK(s3gaze_session_from_json("{\"agents\": [{\"name\": \"x\", \"position\": [0, 1.6, 0], \"facing\": [0, 0, 1], \"audio\": \"missing.wav\"}]}", workdir, "s.json", &o, &s) ==
        S3GAZE_ERR_IO);
  CHECK(strstr(s3gaze_last_error(), "missing.wav") != NULL);
  o.struct_size = 3;
  CHECK(s3gaze_session_open("x.json", &o, &s) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(strstr(s3gaze_last_error(), "struct_size") != NULL);
  s3gaze_options_init(&o);
  o.queue_seconds = 1.0;
  o.max_lag_seconds = 2.0;
  CHECK(s3gaze_session_open("x.json", &o, &s) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(s3gaze_session_open(NULL, NULL, &s) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(s3gaze_push_f32(NULL, 0, NULL, 0, 16000) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(strcmp(s3gaze_status_name(S3GAZE_ERR_QUEUE_FULL), "queue full") == 0);
  s3gaze_session_close(NULL);
  /* a valid scene from JSON text without media: animate needs audio */
  s3gaze_options_init(&o);
  CHECK(s3gaze_session_from_json("{\"agents\": [{\"name\": \"x\", \"position\": [0, 1.6, 0], \"facing\": [0, 0, 1]}, {\"name\": \"y\", \"position\": [0, 1.6, 1.2], \"facing\": [0, 0, -1]}]}",
                                 NULL, NULL, &o, &s) == S3GAZE_OK);
  {
    size_t nf = 0;
    CHECK(s3gaze_animate(s, NULL, NULL, 0, &nf) == S3GAZE_ERR_STATE);
    sprintf(path, "%s/no/such/dir/out.json", workdir);
    CHECK(s3gaze_export(s, NULL, 0, path, NULL) != S3GAZE_OK);
  }
  s3gaze_session_close(s);
}


/* ---- 7. a scene that changes while live ---- */

#define LIVE_KEYS 7
typedef struct live_key {
  double t;
  float pos[3];
  float facing[3]; /* agents: axis-aligned unit vectors (the loader normalises, exactly so here) */
  float salience;  /* hotspots */
} live_key;

static void live_keys(live_key* ann, live_key* cam) {
  int i;
  for (i = 0; i < LIVE_KEYS; ++i) {
    ann[i].t = i == 0 ? 0.0 : 0.85 * i + 0.013;
    ann[i].pos[0] = -0.5f + 0.04f * (float)(i % 3);
    ann[i].pos[1] = 1.6f;
    ann[i].pos[2] = 0.1f * (float)(i % 2);
    ann[i].facing[0] = (i % 3) == 2 ? 0.f : 1.f;
    ann[i].facing[1] = 0.f;
    ann[i].facing[2] = (i % 3) == 2 ? 1.f : 0.f;
    cam[i].t = 0.7 * i;
    cam[i].pos[0] = -1.0f + 0.3f * (float)i;
    cam[i].pos[1] = 1.5f;
    cam[i].pos[2] = 1.5f;
    cam[i].salience = i == 4 ? 0.9f : 0.3f; /* a jump above 0.5: a capture */
  }
}

/* Appends printf-formatted text at out + *n, bounded by cap (stops at a full buffer). */
static void append(char* out, size_t* n, size_t cap, const char* fmt, ...) {
  va_list ap;
  int w;
  if (*n >= cap) return;
  va_start(ap, fmt);
  w = vsnprintf(out + *n, cap - *n, fmt, ap);
  va_end(ap);
  if (w > 0) *n += (size_t)w < cap - *n ? (size_t)w : cap - *n - 1;
}

/* The scene JSON with the first `count` keys of each moving item (into out[0, cap)). */
static void live_json(char* out, size_t cap, const live_key* ann, const live_key* cam, int count) {
  int i;
  size_t n = 0;
  out[0] = '\0';
  append(out, &n, cap, "{\"fps\": 30, \"agents\": [{\"name\": \"ann\", \"partner\": \"ben\", \"keys\": [");
  for (i = 0; i < count; ++i)
    append(out, &n, cap, "%s{\"t\": %.17g, \"position\": [%.9g, %.9g, %.9g], \"facing\": [%.9g, %.9g, %.9g]}",
           i ? ", " : "", ann[i].t, ann[i].pos[0], ann[i].pos[1], ann[i].pos[2], ann[i].facing[0], ann[i].facing[1],
           ann[i].facing[2]);
  append(out, &n, cap,
         "]}, {\"name\": \"ben\", \"position\": [0.5, 1.65, 0.0], \"facing\": [-1, 0, 0]}],"
         " \"hotspots\": [{\"name\": \"cam\", \"keys\": [");
  for (i = 0; i < count; ++i)
    append(out, &n, cap, "%s{\"t\": %.17g, \"position\": [%.9g, %.9g, %.9g], \"salience\": %.9g}", i ? ", " : "",
           cam[i].t, cam[i].pos[0], cam[i].pos[1], cam[i].pos[2], cam[i].salience);
  append(out, &n, cap, "]}]}");
}

static void test_live_scene(void) {
  live_key ann[LIVE_KEYS], cam[LIVE_KEYS];
  static char json[8192];
  s3gaze_options o;
  s3gaze_session *full = NULL, *live = NULL;
  const size_t samples = 16000 * 7;
  float* tr[2];
  const void* ptr[2];
  s3gaze_audio au;
  s3gaze_frame *ref, *still, *got;
  size_t nf = 0, nstill = 0, n = 0, k, i, off;
  int a, next_ann = 1, next_cam = 1;
  const double lat = s3gaze_latency_seconds();
  live_keys(ann, cam);
  s3gaze_options_init(&o);
  o.seed = 13;
  for (a = 0; a < 2; ++a) {
    tr[a] = (float*)malloc(sizeof(float) * samples);
    for (i = 0; i < samples; ++i) {
      const double t = (double)i / 16000.0;
      const int on = ((int)(t / 1.7) % 2) == a;
      tr[a][i] = on ? (float)(0.3 * sin(2 * 3.14159265 * (a ? 120 : 190) * t) * (0.6 + 0.4 * sin(2 * 3.14159265 * 4 * t))) : 0.f;
    }
    ptr[a] = tr[a];
  }
  au.tracks = ptr;
  au.samples = samples;
  au.sample_rate = 16000;
  au.sample_format = S3GAZE_SAMPLES_F32;
  live_json(json, sizeof json, ann, cam, LIVE_KEYS);
  REQUIRE(s3gaze_session_from_json(json, NULL, "live-full", &o, &full) == S3GAZE_OK);
  nf = s3gaze_frame_count_for(full, samples, 16000);
  ref = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * 2 * (nf + 8));
  still = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * 2 * (nf + 8));
  got = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * 2 * (nf + 8));
  REQUIRE(s3gaze_animate(full, &au, ref, nf, &nf) == S3GAZE_OK);
  live_json(json, sizeof json, ann, cam, 1);
  REQUIRE(s3gaze_session_from_json(json, NULL, "live-first-keys", &o, &live) == S3GAZE_OK);
  REQUIRE(s3gaze_animate(live, &au, still, nf, &nstill) == S3GAZE_OK);
  CHECK(nstill == nf);
  CHECK(first_difference(ref, still, 2 * nf) < 2 * nf); /* the motion matters */
  REQUIRE(s3gaze_stream_reset(live) == S3GAZE_OK);
  CHECK(s3gaze_abi_minor() >= 1u);
  for (off = 0; off < samples; off += 160) {
    /* each key before the stream decides past the previous one: before the audio reaches
     * the previous key's time + the latency - 20 ms */
    const double reach = (double)(off + 160) / 16000.0;
    while (next_ann < LIVE_KEYS && reach > ann[next_ann - 1].t + lat - 0.02) {
      CHECK(s3gaze_next_scene_time(live) <= ann[next_ann - 1].t);
      CHECK(s3gaze_set_agent_pose(live, 0, ann[next_ann].t, ann[next_ann].pos, ann[next_ann].facing) == S3GAZE_OK);
      ++next_ann;
    }
    while (next_cam < LIVE_KEYS && reach > cam[next_cam - 1].t + lat - 0.02) {
      CHECK(s3gaze_next_scene_time(live) <= cam[next_cam - 1].t);
      CHECK(s3gaze_set_hotspot(live, 0, cam[next_cam].t, cam[next_cam].pos, cam[next_cam].salience) == S3GAZE_OK);
      ++next_cam;
    }
    for (a = 0; a < 2; ++a) REQUIRE(s3gaze_push_f32(live, (size_t)a, tr[a] + off, 160, 16000) == S3GAZE_OK);
    REQUIRE(s3gaze_pull(live, got + 2 * n, nf + 8 - n, &k) == S3GAZE_OK);
    n += k;
  }
  CHECK(next_ann == LIVE_KEYS && next_cam == LIVE_KEYS);
  /* errors while the stream runs (nothing changed) */
  {
    const float pos[3] = {0.f, 1.6f, 0.f}, fac[3] = {0.f, 0.f, 1.f}, zero[3] = {0.f, 0.f, 0.f};
    const double t = s3gaze_next_scene_time(live) + 10.0;
    CHECK(s3gaze_set_agent_pose(live, 2, t, pos, fac) == S3GAZE_ERR_INVALID_ARGUMENT);
    CHECK(strstr(s3gaze_last_error(), "unknown agent 2") != NULL);
    CHECK(s3gaze_set_hotspot(live, 1, t, pos, 0.5f) == S3GAZE_ERR_INVALID_ARGUMENT);
    CHECK(strstr(s3gaze_last_error(), "unknown hotspot 1") != NULL);
    CHECK(s3gaze_set_agent_pose(live, 0, t, pos, zero) == S3GAZE_ERR_INVALID_ARGUMENT);
    CHECK(s3gaze_set_agent_pose(live, 0, 1.0, pos, fac) == S3GAZE_ERR_OUT_OF_RANGE); /* decided */
    CHECK(strstr(s3gaze_last_error(), "backwards") != NULL);
    CHECK(s3gaze_set_hotspot(live, 0, t, pos, 1.5f) == S3GAZE_ERR_OUT_OF_RANGE);
    CHECK(strstr(s3gaze_last_error(), "salience 1.5 above 1") != NULL);
    CHECK(s3gaze_set_agent_pose(live, 0, t, NULL, fac) == S3GAZE_ERR_INVALID_ARGUMENT);
    CHECK(s3gaze_set_hotspot(live, 0, (double)NAN, pos, 0.5f) == S3GAZE_ERR_NON_FINITE);
  }
  while (s3gaze_stream_finish(live) == S3GAZE_ERR_QUEUE_FULL) {
    REQUIRE(s3gaze_pull(live, got + 2 * n, nf + 8 - n, &k) == S3GAZE_OK);
    n += k;
  }
  do {
    REQUIRE(s3gaze_pull(live, got + 2 * n, nf + 8 - n, &k) == S3GAZE_OK);
    n += k;
  } while (k > 0);
  printf("live scene: %lu frames streamed with %d pose and %d hotspot updates, reference %lu\n", (unsigned long)n,
         LIVE_KEYS - 1, LIVE_KEYS - 1, (unsigned long)nf);
  CHECK(n == nf);
  CHECK(first_difference(ref, got, 2 * nf) == 2 * nf);
  {
    const float pos[3] = {0.f, 1.6f, 0.f}, fac[3] = {0.f, 0.f, 1.f};
    CHECK(s3gaze_set_agent_pose(live, 0, 100.0, pos, fac) == S3GAZE_ERR_STATE); /* after finish */
  }
  /* capacity: keys pending in the future fill the list */
  {
    const float pos[3] = {0.f, 1.6f, 0.f};
    uint32_t j, okays = 0;
    int st = S3GAZE_OK;
    REQUIRE(s3gaze_stream_reset(live) == S3GAZE_OK);
    for (j = 0; j < 2 * s3gaze_max_hotspot_keys() && st == S3GAZE_OK; ++j) {
      st = s3gaze_set_hotspot(live, 0, 1.0 + j, pos, -1.f);
      okays += st == S3GAZE_OK;
    }
    CHECK(st == S3GAZE_ERR_CAPACITY);
    CHECK(okays == s3gaze_max_hotspot_keys() - 1);
    CHECK(strstr(s3gaze_last_error(), "full") != NULL);
  }
  s3gaze_session_close(full);
  s3gaze_session_close(live);
  free(ref);
  free(still);
  free(got);
  free(tr[0]);
  free(tr[1]);
}

/* ---- 8. a scene from JSON text = the same scene from a file ---- */

/* Animates session s offline into a malloc'd copy of its frames (NULL on failure). */
static s3gaze_frame* animate_copy(s3gaze_session* s, size_t* entries) {
  const s3gaze_frame* owned = NULL;
  size_t frames = 0, n = 0;
  s3gaze_frame* copy;
  *entries = 0;
  if (s3gaze_animate(s, NULL, NULL, 0, &frames) != S3GAZE_OK || s3gaze_frames(s, &owned, &n) != S3GAZE_OK) return NULL;
  *entries = n * s3gaze_agent_count(s);
  copy = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * (*entries + 1));
  memcpy(copy, owned, sizeof(s3gaze_frame) * *entries);
  return copy;
}

static void test_json_equals_file(const char* scene, const char* workdir) {
  char dir[1024], text[4096], path[1024];
  const char* slash = strrchr(scene, '/');
  size_t dn = slash ? (size_t)(slash - scene) : 1, na = 0, nb = 0;
  s3gaze_options o;
  s3gaze_session *a = NULL, *b = NULL;
  s3gaze_frame *fa, *fb;
  FILE* f;
  REQUIRE(dn < sizeof dir);
  memcpy(dir, slash ? scene : ".", dn);
  dir[dn] = '\0';
  sprintf(text,
          "{\"fps\": 30, \"script\": \"%s/script.txt\", \"agents\": ["
          "{\"name\": \"alice\", \"position\": [-0.6, 1.6, 0], \"facing\": [1, 0, 0], \"audio\": \"%s/alice.wav\"}, "
          "{\"name\": \"bob\", \"position\": [0.6, 1.7, 0], \"facing\": [-1, 0, 0], \"audio\": \"%s/bob.wav\"}], "
          "\"hotspots\": [{\"name\": \"poster\", \"position\": [0, 1.9, 2.2], \"salience\": 0.6}]}",
          dir, dir, dir);
  sprintf(path, "%s/script_vad.json", workdir);
  f = fopen(path, "w");
  REQUIRE(f != NULL);
  fputs(text, f);
  fclose(f);
  s3gaze_options_init(&o);
  o.seed = 7;
  REQUIRE(s3gaze_session_open(path, &o, &a) == S3GAZE_OK);
  REQUIRE(s3gaze_session_from_json(text, workdir, "script_vad.json", &o, &b) == S3GAZE_OK);
  CHECK(s3gaze_media_samples(a) == s3gaze_media_samples(b) && s3gaze_media_samples(a) > 0);
  fa = animate_copy(a, &na);
  fb = animate_copy(b, &nb);
  CHECK(fa != NULL && fb != NULL && na == nb && na > 1600);
  if (fa && fb && na == nb) CHECK(first_difference(fa, fb, na) == na);
  printf("json text = file: %lu entries\n", (unsigned long)na);
  free(fa);
  free(fb);
  s3gaze_session_close(a);
  s3gaze_session_close(b);
}

/* ---- 9. face scanning on and off; the old (minor 2) options layout ---- */

/* Focus frames of agent a on its partner in frames[0 .. n): the largest distance of the look-at
 * point from the partner's eye midpoint, and how many are further than 2 mm from it. */
static double focus_offsets(const s3gaze_frame* f, size_t n, size_t a, const float eyes[2][3], size_t* focus,
                            size_t* away) {
  size_t k;
  double worst = 0;
  const size_t p = 1 - a;
  *focus = *away = 0;
  for (k = 0; k < n; ++k) {
    const s3gaze_frame* x = &f[k * 2 + a];
    double d = 0;
    int c;
    if (x->state != 0 || x->target != (int32_t)p) continue;
    for (c = 0; c < 3; ++c) d += ((double)x->look_at[c] - eyes[p][c]) * ((double)x->look_at[c] - eyes[p][c]);
    d = sqrt(d);
    ++*focus;
    if (d > 2e-3) ++*away;
    if (d > worst) worst = d;
  }
  return worst;
}

/* s3gaze_options as a program built against a minor-2 header has it (96 bytes). */
typedef struct options_minor2 {
  uint32_t struct_size;
  double fps;
  uint64_t seed;
  int32_t sample_rate[S3GAZE_MAX_AGENTS];
  double queue_seconds;
  int32_t stall_rule;
  double max_lag_seconds;
  uint32_t word_capacity;
  uint32_t tag_capacity;
  int32_t pad_tracks;
} options_minor2;

static void test_face_scan(const char* scene, const char* noscan_path, const char* workdir) {
  const float eyes[2][3] = {{-0.6f, 1.6f, 0.0f}, {0.6f, 1.7f, 0.0f}}; /* the demo's agents (static) */
  s3gaze_options o;
  options_minor2* old;
  s3gaze_session* s = NULL;
  s3gaze_frame *off, *on, *ref;
  size_t n_off = 0, n_on = 0, n_ref = 0, a;
  const int32_t zero = 0;
  char path[1024];
  CHECK(s3gaze_abi_minor() >= 3u);
  /* defaults and sizes */
  memset(&o, 0xab, sizeof o);
  REQUIRE(s3gaze_options_init_sized(&o, (uint32_t)sizeof o) == S3GAZE_OK);
  CHECK(o.struct_size == 104 && sizeof o == 104 && o.face_scan == 1 && o.low_latency == 0 && o.seed == 1);
  CHECK(s3gaze_options_init_sized(&o, 100) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(strstr(s3gaze_last_error(), "size 100") != NULL);
  CHECK(s3gaze_options_init_sized(NULL, 104) == S3GAZE_ERR_INVALID_ARGUMENT);
  s3gaze_options_init(&o);
  o.face_scan = 2;
  CHECK(s3gaze_session_open(scene, &o, &s) == S3GAZE_ERR_INVALID_ARGUMENT && s == NULL);
  CHECK(strstr(s3gaze_last_error(), "face_scan 2") != NULL);
  o.face_scan = 1;
  o.struct_size = 100;
  CHECK(s3gaze_session_open(scene, &o, &s) == S3GAZE_ERR_INVALID_ARGUMENT && s == NULL);
  CHECK(strstr(s3gaze_last_error(), "struct_size is 100") != NULL);

  /* off: the C++ pipeline's frames without face scanning, byte for byte */
  ref = read_reference(noscan_path, &n_ref);
  REQUIRE(ref != NULL && n_ref == g_ref_n);
  s3gaze_options_init(&o);
  o.seed = 7;
  o.fps = 30;
  o.face_scan = 0;
  REQUIRE(s3gaze_session_open(scene, &o, &s) == S3GAZE_OK);
  off = animate_copy(s, &n_off);
  REQUIRE(off != NULL && n_off == n_ref);
  CHECK(first_difference(off, ref, n_ref) == n_ref);
  CHECK(first_difference(off, g_ref, n_ref) < n_ref); /* and not the default's */
  sprintf(path, "%s/capi_7_noscan.json", workdir);
  CHECK(s3gaze_export(s, off, n_off / 2, path, NULL) == S3GAZE_OK);
  s3gaze_session_close(s);
  s = NULL;
  /* the look-at point of focus frames on the partner, at 100 fps (one frame per decision tick;
   * at other rates a frame can blend two ticks' points) */
  for (a = 0; a < 2; ++a) {
    s3gaze_frame* f[2];
    size_t nf[2], focus[2], away[2], scan;
    double worst[2];
    for (scan = 0; scan < 2; ++scan) {
      s3gaze_options_init(&o);
      o.seed = 7;
      o.fps = 100;
      o.face_scan = (int32_t)scan;
      f[scan] = NULL;
      nf[scan] = 0;
      if (s3gaze_session_open(scene, &o, &s) == S3GAZE_OK) f[scan] = animate_copy(s, &nf[scan]);
      s3gaze_session_close(s);
      s = NULL;
      REQUIRE(f[scan] != NULL);
      worst[scan] = focus_offsets(f[scan], nf[scan] / 2, a, eyes, &focus[scan], &away[scan]);
    }
    printf("100 fps, agent %lu: face scan off: %lu focus frames on the partner, largest offset from its eye midpoint "
           "%.2e m; on: %lu of %lu more than 2 mm off it (largest %.3f m)\n",
           (unsigned long)a, (unsigned long)focus[0], worst[0], (unsigned long)away[1], (unsigned long)focus[1], worst[1]);
    CHECK(focus[0] > 100 && worst[0] < 1e-4 && away[0] == 0);
    CHECK(focus[1] > 100 && away[1] > focus[1] / 2 && worst[1] < 0.12);
    free(f[0]);
    free(f[1]);
  }

  /* an old caller: the minor-2 struct (96 bytes, struct_size 96) in an allocation of exactly
   * that size (ASan catches a read past it); the bytes after its last field hold 0, which as
   * face_scan would mean off: the library must not read them, the default (on) applies */
  CHECK(sizeof(options_minor2) == 96);
  old = (options_minor2*)malloc(sizeof *old);
  REQUIRE(old != NULL);
  (s3gaze_options_init)((s3gaze_options*)old);
  CHECK(old->struct_size == 96 && old->seed == 1 && old->queue_seconds == 4.0 && old->pad_tracks == 0);
  old->seed = 7;
  old->fps = 30;
  memcpy((char*)old + 92, &zero, sizeof zero);
  REQUIRE(s3gaze_session_open(scene, (const s3gaze_options*)old, &s) == S3GAZE_OK);
  on = animate_copy(s, &n_on);
  REQUIRE(on != NULL && n_on == g_ref_n);
  CHECK(first_difference(on, g_ref, g_ref_n) == g_ref_n);
  s3gaze_session_close(s);
  s = NULL;
  /* the same through s3gaze_options_init_sized(o, 96) */
  CHECK(s3gaze_options_init_sized((s3gaze_options*)old, 96) == S3GAZE_OK && old->struct_size == 96);
  old->seed = 7;
  old->fps = 30;
  REQUIRE(s3gaze_session_open(scene, (const s3gaze_options*)old, &s) == S3GAZE_OK);
  free(on);
  on = animate_copy(s, &n_on);
  REQUIRE(on != NULL && n_on == g_ref_n);
  CHECK(first_difference(on, g_ref, g_ref_n) == g_ref_n);
  printf("old 96-byte options: %lu entries, the default's (face scanning)\n", (unsigned long)n_on);
  s3gaze_session_close(s);
  free(old);
  free(on);
  free(off);
  free(ref);
}

/* s3gaze_options.low_latency = 1: pipeline<low_latency_config>; offline == streamed, not the
 * default's frames, its own latency (2294 samples at 16 kHz). */
static void test_low_latency(const char* scene) {
  s3gaze_options o;
  s3gaze_session* s = NULL;
  const s3gaze_frame* owned = NULL;
  s3gaze_frame *off, *out;
  float* tr[2] = {NULL, NULL};
  size_t n[2] = {0, 0}, frames = 0, got, differ = 0, i;
  int32_t rate[2] = {0, 0};
  const size_t blocks[2] = {160, 777};
  char path[1024];
  const char* slash = strrchr(scene, '/');
  int a;
  s3gaze_options_init(&o);
  CHECK(o.low_latency == 0);
  o.low_latency = 2;
  CHECK(s3gaze_session_open(scene, &o, &s) == S3GAZE_ERR_INVALID_ARGUMENT);
  CHECK(strstr(s3gaze_last_error(), "low_latency") != NULL);
  o.low_latency = 1;
  o.seed = 7;
  o.fps = 30;
  REQUIRE(s3gaze_session_open(scene, &o, &s) == S3GAZE_OK);
  CHECK(fabs(s3gaze_session_latency_seconds(s) - 2294.0 / 16000.0) < 1e-12);
  CHECK(s3gaze_session_latency_seconds(s) <= 0.150);
  CHECK(s3gaze_session_latency_seconds(NULL) == 0.0);
  CHECK(s3gaze_abi_minor() >= 3);
  REQUIRE(s3gaze_animate(s, NULL, NULL, 0, &frames) == S3GAZE_OK);
  REQUIRE(s3gaze_frames(s, &owned, &frames) == S3GAZE_OK);
  REQUIRE(frames * 2 == g_ref_n);
  off = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * g_ref_n);
  memcpy(off, owned, sizeof(s3gaze_frame) * g_ref_n);
  for (i = 0; i < g_ref_n; ++i) differ += memcmp(off + i, g_ref + i, sizeof *off) != 0;
  CHECK(differ > g_ref_n / 2); /* not the default configuration's frames */
  for (a = 0; a < 2; ++a) {
    sprintf(path, "%.*s/%s.wav", (int)(slash ? slash - scene : 1), slash ? scene : ".", a == 0 ? "alice" : "bob");
    REQUIRE(s3gaze_read_wav(path, &tr[a], &n[a], &rate[a]) == S3GAZE_OK);
  }
  REQUIRE(s3gaze_stream_reset(s) == S3GAZE_OK);
  out = (s3gaze_frame*)malloc(sizeof(s3gaze_frame) * (g_ref_n + 64));
  got = stream_all(s, tr, n[0], rate, blocks, out, g_ref_n / 2 + 32);
  printf("low latency: %lu frames streamed, %lu of %lu entries differ from the default\n", (unsigned long)got,
         (unsigned long)differ, (unsigned long)g_ref_n);
  CHECK(got * 2 == g_ref_n);
  CHECK(first_difference(out, off, g_ref_n) == g_ref_n);
  s3gaze_session_close(s);
  s = NULL;
  s3gaze_options_init(&o);
  REQUIRE(s3gaze_session_open(scene, &o, &s) == S3GAZE_OK);
  CHECK(s3gaze_session_latency_seconds(s) == s3gaze_latency_seconds());
  s3gaze_session_close(s);
  free(out);
  free(off);
  s3gaze_free(tr[0]);
  s3gaze_free(tr[1]);
}

int main(int argc, char** argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: capi_test_c SCENE REFERENCE.bin WORKDIR NOSCAN_REFERENCE.bin\n");
    return 2;
  }
  g_ref = read_reference(argv[2], &g_ref_n);
  if (!g_ref || g_ref_n == 0) {
    fprintf(stderr, "cannot read the reference frames %s\n", argv[2]);
    return 1;
  }
  test_offline(argv[1], argv[3]);
  test_streaming(argv[1]);
  test_low_latency(argv[1]);
  test_structs_resampled();
  test_stall_rules();
  test_errors(argv[3]);
  test_live_scene();
  test_json_equals_file(argv[1], argv[3]);
  test_face_scan(argv[1], argv[4], argv[3]);
  free(g_ref);
  if (g_failures) {
    fprintf(stderr, "%d check(s) failed\n", g_failures);
    return 1;
  }
  printf("all C API checks passed\n");
  return 0;
}
