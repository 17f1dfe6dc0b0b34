// SPDX-License-Identifier: MIT
/* s3gaze_wasm.c: the few entry points the JavaScript package needs on top of the C API
 * (bindings/c/include/s3gaze.h), compiled with it into one WebAssembly module by build.sh.
 *
 * - s3gw_open: a session from scene JSON text (no media) with the options JavaScript sets,
 *   so JavaScript never lays out s3gaze_options.
 * - s3gw_pull: pulls the ready frames and splits them into per-field arrays (structure of
 *   arrays, frame-major [k * agents + a]) held by this file, whose addresses stay fixed for
 *   the session: the package keeps one typed-array view per field and never allocates per
 *   block.
 * - s3gw_push_tag: a tag from scalars.
 * Nothing here allocates after s3gw_open. */
#include <stdlib.h>
#include <string.h>

#include "s3gaze.h"

typedef struct s3gw {
  s3gaze_session* s;
  size_t agents, cap; /* cap: frames per s3gw_pull */
  s3gaze_frame* tmp;
  float *head, *eye_left, *eye_right, *look_at, *blink, *p_avert, *speech, *lid;
  int32_t *state, *target;
} s3gw;

void s3gw_close(s3gw* g) {
  if (!g) return;
  s3gaze_session_close(g->s);
  free(g->tmp);
  free(g->head);
  free(g->eye_left);
  free(g->eye_right);
  free(g->look_at);
  free(g->blink);
  free(g->p_avert);
  free(g->speech);
  free(g->lid);
  free(g->state);
  free(g->target);
  free(g);
}

/* rates: agent_count entries (NULL = 16000 each). face_scan: s3gaze_options.face_scan (1 on, 0
 * off); low_latency: s3gaze_options.low_latency. Returns NULL on failure (s3gaze_last_error). */
s3gw* s3gw_open(const char* json, const char* name, double fps, double seed, const int32_t* rates, size_t rate_count,
                double queue_seconds, int stall_rule, double max_lag_seconds, size_t cap, int face_scan,
                int low_latency) {
  s3gaze_options o;
  s3gaze_options_init(&o);
  o.fps = fps;
  o.seed = (uint64_t)seed;
  for (size_t a = 0; a < rate_count && a < 8; ++a) o.sample_rate[a] = rates[a];
  if (queue_seconds > 0) o.queue_seconds = queue_seconds;
  o.stall_rule = stall_rule;
  if (max_lag_seconds > 0) o.max_lag_seconds = max_lag_seconds;
  o.face_scan = face_scan;
  o.low_latency = low_latency ? 1 : 0; /* pipeline::low_latency_config (docs/latency.md) */
  s3gw* g = (s3gw*)calloc(1, sizeof *g);
  if (!g) return NULL;
  if (s3gaze_session_from_json(json, NULL, name, &o, &g->s) != S3GAZE_OK) {
    free(g);
    return NULL;
  }
  g->agents = s3gaze_agent_count(g->s);
  g->cap = cap ? cap : 64;
  const size_t m = g->cap * g->agents;
  g->tmp = (s3gaze_frame*)calloc(m, sizeof(s3gaze_frame));
  g->head = (float*)calloc(m * 3, sizeof(float));
  g->eye_left = (float*)calloc(m * 2, sizeof(float));
  g->eye_right = (float*)calloc(m * 2, sizeof(float));
  g->look_at = (float*)calloc(m * 3, sizeof(float));
  g->blink = (float*)calloc(m, sizeof(float));
  g->p_avert = (float*)calloc(m, sizeof(float));
  g->speech = (float*)calloc(m, sizeof(float));
  g->lid = (float*)calloc(m * 2, sizeof(float));
  g->state = (int32_t*)calloc(m, sizeof(int32_t));
  g->target = (int32_t*)calloc(m, sizeof(int32_t));
  if (!g->tmp || !g->head || !g->eye_left || !g->eye_right || !g->look_at || !g->blink || !g->p_avert || !g->speech ||
      !g->lid || !g->state || !g->target) {
    s3gw_close(g);
    return NULL;
  }
  return g;
}

s3gaze_session* s3gw_session(s3gw* g) { return g->s; }
size_t s3gw_agents(const s3gw* g) { return g->agents; }
size_t s3gw_capacity(const s3gw* g) { return g->cap; }

/* Field addresses: 0 head, 1 eye_left, 2 eye_right, 3 look_at, 4 blink, 5 p_avert, 6 speech,
 * 7 state, 8 target, 9 lid (left, right: s3gaze_frame_lids). */
void* s3gw_field(const s3gw* g, int field) {
  switch (field) {
    case 0: return g->head;
    case 1: return g->eye_left;
    case 2: return g->eye_right;
    case 3: return g->look_at;
    case 4: return g->blink;
    case 5: return g->p_avert;
    case 6: return g->speech;
    case 7: return g->state;
    case 8: return g->target;
    case 9: return g->lid;
    default: return NULL;
  }
}

/* Pulls up to the capacity's frames into the field arrays. Returns the frame count, or -1 on
 * failure (s3gaze_last_error). */
int s3gw_pull(s3gw* g) {
  size_t got = 0;
  if (s3gaze_pull(g->s, g->tmp, g->cap, &got) != S3GAZE_OK) return -1;
  const size_t m = got * g->agents;
  for (size_t i = 0; i < m; ++i) {
    const s3gaze_frame* f = &g->tmp[i];
    memcpy(g->head + 3 * i, f->head, sizeof f->head);
    memcpy(g->eye_left + 2 * i, f->eye_left, sizeof f->eye_left);
    memcpy(g->eye_right + 2 * i, f->eye_right, sizeof f->eye_right);
    memcpy(g->look_at + 3 * i, f->look_at, sizeof f->look_at);
    g->blink[i] = f->blink;
    g->p_avert[i] = f->p_avert;
    g->speech[i] = f->speech;
    g->state[i] = f->state;
    g->target[i] = f->target;
    (void)s3gaze_frame_lids(f, g->lid + 2 * i);
  }
  return (int)got;
}

int s3gw_push_tag(s3gw* g, int kind, int agent, int target_hotspot, int target_agent, double start_s, double end_s,
                  double amplitude_deg, double duration_s) {
  s3gaze_tag t;
  t.kind = kind;
  t.agent = agent;
  t.target_hotspot = target_hotspot;
  t.target_agent = target_agent;
  t.start_s = start_s;
  t.end_s = end_s;
  t.amplitude_deg = (float)amplitude_deg;
  t.duration_s = (float)duration_s;
  return s3gaze_push_tag(g->s, &t);
}

/* samples_in[a], silence_filled[a], samples_dropped[a] (which 0..2), or processed (3), emitted (4). */
double s3gw_stat(const s3gw* g, int which, int agent) {
  s3gaze_stream_stats st;
  if (s3gaze_stream_get_stats(g->s, &st) != S3GAZE_OK) return -1;
  if (agent < 0 || agent >= 8) agent = 0;
  switch (which) {
    case 0: return (double)st.samples_in[agent];
    case 1: return (double)st.silence_filled[agent];
    case 2: return (double)st.samples_dropped[agent];
    case 3: return (double)st.samples_processed;
    case 4: return (double)st.frames_emitted;
    default: return -1;
  }
}
