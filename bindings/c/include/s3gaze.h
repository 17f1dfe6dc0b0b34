// SPDX-License-Identifier: MIT
/* s3gaze.h: the C API of s3gaze (C99; a stable ABI over the header-only C++ library).
 *
 * One shared library (libs3gaze.so, s3gaze.dll, libs3gaze.dylib) exports the functions
 * below and nothing else. Handles are opaque; only plain C types cross the boundary.
 *
 *   s3gaze_options o;  s3gaze_options_init(&o);  o.seed = 42;
 *   s3gaze_session* s;
 *   if (s3gaze_session_open("scene.json", &o, &s) != S3GAZE_OK) {
 *     fprintf(stderr, "%s\n", s3gaze_last_error());   // "scene.json: /agents/0/position: ..."
 *     return 2;
 *   }
 *   size_t n;  const s3gaze_frame* f;
 *   s3gaze_animate(s, NULL, NULL, 0, &n);           // offline, the scene's own audio
 *   s3gaze_frames(s, &f, &n);                       // library-owned: n frames * agent count
 *   s3gaze_export(s, f, n, "out.glb", NULL);
 *   s3gaze_session_close(s);
 *
 * Units and axes: those of the C++ API (docs/conventions.md): right-handed, Y up, a character
 * faces its local +Z, yaw positive to the character's left, pitch positive downward; metres,
 * seconds; ANGLES IN RADIANS in s3gaze_frame (exactly the C++ pipeline's agent_frame values;
 * the exported files use degrees).
 *
 * Errors: every function returns an s3gaze_status; on failure s3gaze_last_error() gives a
 * message naming the problem ("FILE: PLACE: PROBLEM" for bad files, the argument and its value
 * for bad calls). The library never aborts on bad input and never lets a C++ exception out:
 * inputs are checked before they reach the core. (The core's internal asserts guard
 * programming errors of the library itself; inside the shared library they call a handler
 * that records the message for s3gaze_last_error() and prints it; the core then aborts, as
 * its S3GAZE_ASSERT_MODE_HANDLER mode does after a handler returns. No input reaching them
 * is known; a report is a bug.)
 *
 * Threads: a session belongs to one thread at a time (no locks inside; use one session per
 * thread, or hand a session over with your own synchronisation). Different sessions are
 * independent. s3gaze_last_error() is per thread.
 *
 * Real time: s3gaze_push_f32/_i16, s3gaze_push_word, s3gaze_push_tag, s3gaze_pull,
 * s3gaze_stream_finish and the query functions neither allocate, lock nor make system calls
 * (tested: an allocation-counting test and a seccomp-strict test in bindings/c/tests).
 * Everything that allocates happens in s3gaze_session_*() creation, s3gaze_stream_reset(),
 * s3gaze_animate(), s3gaze_export() and s3gaze_features(). (The per-thread error buffer is
 * thread-local storage; when the library is loaded with dlopen - Python, C# - the first touch
 * on a thread may allocate it: creating the session on the streaming thread touches it.)
 *
 * Web builds: the API uses no threads, no locks and only plain C types, for an emscripten build.
 */
#ifndef S3GAZE_H
#define S3GAZE_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) || defined(__CYGWIN__)
#if defined(S3GAZE_BUILDING_CAPI)
#define S3GAZE_API __declspec(dllexport)
#elif defined(S3GAZE_STATIC)
#define S3GAZE_API
#else
#define S3GAZE_API __declspec(dllimport)
#endif
#elif defined(__GNUC__) || defined(__clang__)
#define S3GAZE_API __attribute__((visibility("default")))
#else
#define S3GAZE_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ABI version: bumped on any incompatible change of a struct or a signature below. A
 * program checks s3gaze_abi_version() == S3GAZE_ABI_VERSION at start-up. */
#define S3GAZE_ABI_VERSION 1u
S3GAZE_API uint32_t s3gaze_abi_version(void);
/* Minor ABI version: bumped when functions are added or fields are appended to s3gaze_options
 * (compatible: programs built against an older minor keep working). A program that calls a
 * function or sets a field added in minor m checks s3gaze_abi_minor() >= m. Minor 1:
 * s3gaze_set_agent_pose, s3gaze_set_hotspot, s3gaze_next_scene_time, s3gaze_abi_minor.
 * Minor 2: s3gaze_frame_lids. Minor 3: s3gaze_options.face_scan and
 * s3gaze_options.low_latency, s3gaze_options_init_sized, s3gaze_session_latency_seconds.
 * (Libraries without s3gaze_abi_minor are minor 0.) */
#define S3GAZE_ABI_MINOR 3u
S3GAZE_API uint32_t s3gaze_abi_minor(void);
/* Library version, e.g. "0.1.0". */
S3GAZE_API const char* s3gaze_version(void);

/* The most agents a session holds (the pipeline's agent limit): the size of the per-agent
 * arrays of s3gaze_options and s3gaze_stream_stats. */
#define S3GAZE_MAX_AGENTS 8

typedef enum s3gaze_status {
  S3GAZE_OK = 0,
  S3GAZE_ERR_INVALID_ARGUMENT = 1, /* a NULL pointer, a bad index, size or value */
  S3GAZE_ERR_BAD_INPUT = 2,        /* a file or JSON text is malformed or inconsistent */
  S3GAZE_ERR_IO = 3,               /* a file could not be read or written */
  S3GAZE_ERR_CAPACITY = 4,         /* a fixed capacity (agents, hotspots, keys, words, tags) */
  S3GAZE_ERR_QUEUE_FULL = 5,       /* streaming: no room now; pull frames / push other agents */
  S3GAZE_ERR_NON_FINITE = 6,       /* NaN or infinity in samples or times */
  S3GAZE_ERR_OUT_OF_RANGE = 7,     /* e.g. a tag whose start is already decided */
  S3GAZE_ERR_STATE = 8,            /* call out of order (e.g. push after finish) */
  S3GAZE_ERR_NO_MEMORY = 9,
  S3GAZE_ERR_INTERNAL = 10         /* a bug: please report */
} s3gaze_status;

/* Message of the last failed call on this thread ("" if none). Valid until the next failing
 * call on this thread. */
S3GAZE_API const char* s3gaze_last_error(void);
/* "ok", "invalid argument", ... */
S3GAZE_API const char* s3gaze_status_name(int status);

/* Limits of the library's default configuration (pipeline::default_config). */
S3GAZE_API uint32_t s3gaze_max_agents(void);
S3GAZE_API uint32_t s3gaze_max_hotspots(void);
S3GAZE_API uint32_t s3gaze_max_hotspot_keys(void);
/* Pipeline latency: frame k is released once every agent's audio reaches
 * k / fps + s3gaze_latency_seconds(). */
S3GAZE_API double s3gaze_latency_seconds(void);

/* ---- frames ------------------------------------------------------------------------------ */

/* One frame of one agent (60 bytes, no padding). Arrays of frames are frame-major: frame k of
 * agent a is at [k * agent_count + a]. */
typedef struct s3gaze_frame {
  float head[3];      /* pitch, yaw, roll (radians), relative to the agent's facing */
  float eye_left[2];  /* pitch, yaw (radians), local to the head */
  float eye_right[2]; /* pitch, yaw (radians), local to the head */
  float look_at[3];   /* world point looked at (metres) */
  float p_avert;      /* aversion probability of the network, 0..1 */
  float blink;        /* eyelid closure, 0 open .. 1 closed */
  float speech;       /* this agent speaking, 0 or 1 */
  int32_t state;      /* 0 focus on the partner, 1 averted */
  int32_t target;     /* index into s3gaze_target_name(), -1 none */
} s3gaze_frame;

/* ---- scene ------------------------------------------------------------------------------- */

typedef struct s3gaze_agent_desc {
  const char* name;          /* unique, < 32 bytes */
  float position[3];         /* eye midpoint (metres) */
  float facing[3];           /* facing direction (the horizontal part is used) */
  int32_t partner;           /* initial partner agent index, -1: the nearest one in front */
  float aversion_frequency;  /* 1 = default, 0 = never looks away */
  float aversion_amplitude;  /* 1 = default */
} s3gaze_agent_desc;

typedef struct s3gaze_hotspot_key {
  double t;                  /* seconds, non-decreasing along the keys */
  float position[3];
  float salience;            /* 0..1 */
} s3gaze_hotspot_key;

typedef struct s3gaze_hotspot_desc {
  const char* name;          /* unique, < 32 bytes */
  const s3gaze_hotspot_key* keys;  /* 1 key = static; more = a moving hotspot (linear) */
  size_t key_count;          /* 1 .. s3gaze_max_hotspot_keys() */
} s3gaze_hotspot_desc;

/* Values of s3gaze_options.stall_rule: what streaming does when one agent's audio stops
 * arriving while the others' keep coming (frames need every agent's audio up to their time). */
typedef enum s3gaze_stall_rule {
  /* Wait: the other agents' audio stays queued; when a queue is full, pushing to it returns
   * S3GAZE_ERR_QUEUE_FULL (nothing consumed) until the late agent catches up. */
  S3GAZE_STALL_WAIT = 0,
  /* Silence: an agent more than max_lag_seconds behind the most advanced agent is assumed
   * silent up to (most advanced - max_lag_seconds); its audio for that stretch, when it comes
   * later, is dropped (s3gaze_stream_stats counts it). */
  S3GAZE_STALL_SILENCE = 1
} s3gaze_stall_rule;

/* Options of a session. Initialise with s3gaze_options_init(), then change fields.
 *
 * Versions: struct_size says which fields the caller's struct has. Fields are only appended,
 * and each minor ABI that appends some makes the struct larger. The library accepts the size
 * of its own layout and of every earlier one; the fields a smaller (older) struct lacks take
 * their defaults, and nothing past struct_size is read. Sizes: 96 bytes up to minor 2 (fields
 * up to pad_tracks), 104 bytes from minor 3 (face_scan, low_latency). */
typedef struct s3gaze_options {
  uint32_t struct_size;      /* sizeof(s3gaze_options); set by s3gaze_options_init */
  double fps;                /* output frame rate; 0 = the scene's (30 if it has none) */
  uint64_t seed;             /* all randomness derives from it (default 1) */
  /* streaming */
  int32_t sample_rate[S3GAZE_MAX_AGENTS]; /* per agent: the rate its pushes use (0 = 16000); 4000..384000 */
  double queue_seconds;      /* per-agent audio queue (default 4 s) */
  int32_t stall_rule;        /* s3gaze_stall_rule (default S3GAZE_STALL_WAIT) */
  double max_lag_seconds;    /* S3GAZE_STALL_SILENCE: allowed lag (default 0.5 s, < queue) */
  uint32_t word_capacity;    /* words pushed while streaming (default 4096 per agent) */
  uint32_t tag_capacity;     /* tags pushed while streaming (default 256) */
  int32_t pad_tracks;        /* loading a scene's media: pad shorter tracks with silence (default 0) */
  /* minor ABI 3 (struct_size 104) */
  int32_t face_scan;         /* 1 (default): in focus on the partner the fixations move about the
                              * partner's face (eyes, between them, toward the mouth); 0: gaze holds
                              * the partner's eye midpoint (the tool's --no-face-scan) */
  int32_t low_latency;       /* 1: the live configuration (pipeline::low_latency_config): frames
                              * 143 ms after their audio instead of 1.3 s, at a realism cost
                              * (docs/latency.md); s3gaze_session_latency_seconds. Default 0 */
} s3gaze_options;

/* Fills *o with the defaults for a struct of `size` bytes (sizeof(s3gaze_options) of the
 * caller's header: 96 or 104) and sets struct_size = size; writes nothing past `size`.
 * S3GAZE_ERR_INVALID_ARGUMENT (nothing written) for NULL or a size the library does not know. */
S3GAZE_API int s3gaze_options_init_sized(s3gaze_options* o, uint32_t size);
/* The minor-0 entry point, kept for programs built against an older header: fills the 96-byte
 * layout of minor 2 (struct_size 96; face_scan and later fields untouched, the library uses
 * their defaults). Programs built against this header call s3gaze_options_init_sized through
 * the macro below, which passes their struct's size. */
S3GAZE_API void(s3gaze_options_init)(s3gaze_options* o);
#define s3gaze_options_init(o) ((void)s3gaze_options_init_sized((o), (uint32_t)sizeof *(o)))

typedef struct s3gaze_session s3gaze_session;
/* The session's pipeline latency (s3gaze_latency_seconds(), or 0.143 with
 * s3gaze_options.low_latency = 1); 0 for NULL. Minor 3. */
S3GAZE_API double s3gaze_session_latency_seconds(const s3gaze_session* s);

/* From a scene file (docs/scene-schema.md): loads the scene and the media it names (per-agent
 * WAVs or a mix + RTTM, transcripts, the tagged script), paths relative to the file. */
S3GAZE_API int s3gaze_session_open(const char* scene_path, const s3gaze_options* o, s3gaze_session** out);
/* From scene JSON text; `base_dir` resolves the media paths in it (NULL = current directory);
 * `name` is used in error messages (NULL = "<scene>"). Media named in it are loaded as
 * s3gaze_session_open loads them; a scene that names none loads without (give audio to
 * s3gaze_animate or push it). */
S3GAZE_API int s3gaze_session_from_json(const char* json_text, const char* base_dir, const char* name,
                                        const s3gaze_options* o, s3gaze_session** out);
/* From plain structs (no media: give audio to s3gaze_animate or push it). */
S3GAZE_API int s3gaze_session_from_structs(const s3gaze_agent_desc* agents, size_t agent_count,
                                           const s3gaze_hotspot_desc* hotspots, size_t hotspot_count,
                                           const s3gaze_options* o, s3gaze_session** out);
/* NULL is accepted. */
S3GAZE_API void s3gaze_session_close(s3gaze_session* s);

S3GAZE_API size_t s3gaze_agent_count(const s3gaze_session* s);
S3GAZE_API double s3gaze_fps(const s3gaze_session* s);
/* Agent name (NULL for a bad index); valid while the session lives. */
S3GAZE_API const char* s3gaze_agent_name(const s3gaze_session* s, size_t agent);
/* Names s3gaze_frame.target indexes: agents, then hotspots. */
S3GAZE_API size_t s3gaze_target_count(const s3gaze_session* s);
S3GAZE_API const char* s3gaze_target_name(const s3gaze_session* s, size_t index);
/* Samples (16 kHz) of the media loaded with the scene, 0 if none. */
S3GAZE_API size_t s3gaze_media_samples(const s3gaze_session* s);

/* ---- offline ----------------------------------------------------------------------------- */

#define S3GAZE_SAMPLES_F32 0
#define S3GAZE_SAMPLES_I16 1

/* Caller audio: one track per agent, all of `samples` samples at `sample_rate`. */
typedef struct s3gaze_audio {
  const void* const* tracks;  /* agent_count pointers to float (in [-1, 1]) or int16 samples */
  size_t samples;
  int32_t sample_rate;        /* 4000..384000; resampled to 16 kHz as the file loader does */
  int32_t sample_format;      /* S3GAZE_SAMPLES_F32 or S3GAZE_SAMPLES_I16 */
} s3gaze_audio;

/* Number of frames s3gaze_animate writes for `samples` samples at `sample_rate`
 * (audio NULL: the scene's media). */
S3GAZE_API size_t s3gaze_frame_count_for(const s3gaze_session* s, size_t samples, int32_t sample_rate);

/* Animates whole tracks: `audio` (NULL = the media loaded with the scene). With `out` non-NULL
 * the frames go there (out_capacity frames of agent_count entries each; too small is
 * S3GAZE_ERR_CAPACITY, nothing written); with `out` NULL they are kept in the session
 * (s3gaze_frames). *frames_out = frames written. Ends any stream in progress. */
S3GAZE_API int s3gaze_animate(s3gaze_session* s, const s3gaze_audio* audio, s3gaze_frame* out,
                              size_t out_capacity, size_t* frames_out);
/* The frames of the last s3gaze_animate(out = NULL), owned by the session. */
S3GAZE_API int s3gaze_frames(const s3gaze_session* s, const s3gaze_frame** frames, size_t* frame_count);

/* Upper-lid closure of the left and right eye of a frame (minor ABI 2): 0 the level-gaze lid,
 * 1 closed, negative raised. The lid follows each eye's pitch (down 1:1, up 0.8:1, closed at
 * 50 deg down) and includes the blink: c = g + (1 - g) * blink (docs/output-formats.md,
 * "Eyelids"): the values the pipeline gives its own frames (the JSON's "lid"). */
S3GAZE_API int s3gaze_frame_lids(const s3gaze_frame* frame, float lids[2]);

/* ---- streaming --------------------------------------------------------------------------- */

/* A session is ready to stream once created. s3gaze_stream_reset starts a new stream
 * (allocates: not real-time). Words and tags loaded with the scene apply to every stream. */
S3GAZE_API int s3gaze_stream_reset(s3gaze_session* s);

/* Queues audio of one agent (at the rate declared in s3gaze_options.sample_rate[agent]; the
 * `sample_rate` argument must equal it). Frames are computed as soon as every agent's audio
 * reaches their time. S3GAZE_ERR_QUEUE_FULL: nothing was consumed (see s3gaze_stall_rule and
 * pull frames). Real-time safe. */
S3GAZE_API int s3gaze_push_f32(s3gaze_session* s, size_t agent, const float* samples, size_t n, int32_t sample_rate);
S3GAZE_API int s3gaze_push_i16(s3gaze_session* s, size_t agent, const int16_t* samples, size_t n, int32_t sample_rate);

/* A word of an agent (in start order): improves turn timing for ticks decided after it. */
S3GAZE_API int s3gaze_push_word(s3gaze_session* s, size_t agent, double start_s, double end_s, int ends_sentence);

typedef enum s3gaze_tag_kind {
  S3GAZE_TAG_AVERT_UP = 0, S3GAZE_TAG_AVERT_DOWN, S3GAZE_TAG_AVERT_LEFT, S3GAZE_TAG_AVERT_RIGHT,
  S3GAZE_TAG_NO_AVERSION, S3GAZE_TAG_AVERSION, S3GAZE_TAG_LOOK_AT,
  S3GAZE_TAG_NOD, S3GAZE_TAG_SHAKE, S3GAZE_TAG_TILT, S3GAZE_TAG_EYE_ROLL, S3GAZE_TAG_LOOK_UP
} s3gaze_tag_kind;

typedef struct s3gaze_tag {
  int32_t kind;              /* s3gaze_tag_kind */
  int32_t agent;             /* whose line holds the tag */
  int32_t target_hotspot;    /* look-at: hotspot index or -1 */
  int32_t target_agent;      /* look-at: agent index or -1 */
  double start_s, end_s;     /* gestures nod/shake: start_s == end_s is a point gesture */
  float amplitude_deg;       /* gestures: amp=, 0 = default */
  float duration_s;          /* gestures: dur=, 0 = default */
} s3gaze_tag;

/* A script tag while streaming. Accepted iff its start is not decided yet
 * (start_s >= s3gaze_next_tag_time()); then the frames equal an offline run given the tag.
 * A later start is S3GAZE_ERR_OUT_OF_RANGE and changes nothing. */
S3GAZE_API int s3gaze_push_tag(s3gaze_session* s, const s3gaze_tag* tag);
S3GAZE_API double s3gaze_next_tag_time(const s3gaze_session* s);

/* A scene that changes while live (minor ABI 1): the pose of an agent or the position and
 * salience of a hotspot at stream time t (seconds), e.g. the user's camera as the partner
 * agent or as a hotspot. Each call appends a key to the item's keys in the streaming scene
 * (docs/scene-schema.md): positions are interpolated linearly from the previous key, facing
 * by normalised linear interpolation, the last key is held. A key pushed before the stream
 * decides past the previous key (the decided time, s3gaze_next_scene_time(), trails the audio
 * by s3gaze_latency_seconds()) gives exactly the frames of the same keys in the scene file;
 * a later one holds the decided past at the previous key and moves from there.
 *   position: eye midpoint (agents) / the point (hotspots), world metres; NULL (hotspots
 *   only) = the previous key's. facing: world direction, not zero. salience: 0..1, negative =
 *   the previous key's.
 * Errors (nothing changed): S3GAZE_ERR_INVALID_ARGUMENT an unknown agent / hotspot index or a
 * zero facing; S3GAZE_ERR_OUT_OF_RANGE time going backwards (t before the item's last key or
 * before s3gaze_next_scene_time()) or a salience above 1; S3GAZE_ERR_CAPACITY the item's key
 * list is full (s3gaze_max_hotspot_keys() keys pending in the future: update at most ~45
 * times per second with the default latency); S3GAZE_ERR_NON_FINITE; S3GAZE_ERR_STATE no
 * stream in progress. Real-time safe. A new stream (s3gaze_stream_reset, s3gaze_animate)
 * starts again from the scene as loaded. */
S3GAZE_API int s3gaze_set_agent_pose(s3gaze_session* s, size_t agent, double t, const float position[3],
                                     const float facing[3]);
S3GAZE_API int s3gaze_set_hotspot(s3gaze_session* s, size_t hotspot, double t, const float position[3], float salience);
/* Earliest time s3gaze_set_agent_pose / s3gaze_set_hotspot accept (= s3gaze_next_tag_time). */
S3GAZE_API double s3gaze_next_scene_time(const s3gaze_session* s);

/* Copies up to max_frames ready frames (each agent_count entries) into out. */
S3GAZE_API int s3gaze_pull(s3gaze_session* s, s3gaze_frame* out, size_t max_frames, size_t* frames_out);
/* Frames ready to pull. */
S3GAZE_API size_t s3gaze_frames_ready(const s3gaze_session* s);

/* Ends the stream: agents behind the most advanced one are padded with silence, the pipeline
 * is flushed and the remaining frames become ready. S3GAZE_ERR_QUEUE_FULL: pull the ready
 * frames and call it again. After it, pushes fail until s3gaze_stream_reset. */
S3GAZE_API int s3gaze_stream_finish(s3gaze_session* s);

typedef struct s3gaze_stream_stats {
  uint64_t samples_in[S3GAZE_MAX_AGENTS];      /* 16 kHz samples received per agent (after resampling) */
  uint64_t silence_filled[S3GAZE_MAX_AGENTS];  /* samples assumed silent by S3GAZE_STALL_SILENCE */
  uint64_t samples_dropped[S3GAZE_MAX_AGENTS]; /* late samples dropped because silence had covered them */
  uint64_t samples_processed;   /* per agent, into the pipeline */
  uint64_t frames_emitted;
} s3gaze_stream_stats;
S3GAZE_API int s3gaze_stream_get_stats(const s3gaze_session* s, s3gaze_stream_stats* out);

/* ---- export ------------------------------------------------------------------------------ */

/* Writes frames (frame_count frames of this session's agents) to `path` in `format` ("json",
 * "csv", "bvh", "gltf", "glb", "livelink", "arkit", "anim", "svg"; NULL = from the
 * extension). Atomic; errors name the path. */
S3GAZE_API int s3gaze_export(const s3gaze_session* s, const s3gaze_frame* frames, size_t frame_count,
                             const char* path, const char* format);

/* ---- audio helpers ----------------------------------------------------------------------- */

/* Reads a WAV (any PCM/float layout; channels averaged) at its own rate into a buffer owned by
 * the caller, freed with s3gaze_free. */
S3GAZE_API int s3gaze_read_wav(const char* path, float** samples, size_t* n, int32_t* sample_rate);
S3GAZE_API void s3gaze_free(void* p);

/* The audio front end's features at 100 frames/s (what the networks see; as `s3gaze features`). */
typedef struct s3gaze_feature_frame {
  float mfcc[13];
  float logfbank[26];
  float ssc[26];
  float mel[64];
  float energy_db;
  float f0_hz;
  float voiced;    /* 0 or 1 */
  float speech;    /* 0 or 1 */
  float periodicity;
} s3gaze_feature_frame;

/* out NULL: *frames_out = the number of frames. Otherwise writes up to out_capacity frames. */
S3GAZE_API int s3gaze_features(const float* samples, size_t n, int32_t sample_rate, s3gaze_feature_frame* out,
                               size_t out_capacity, size_t* frames_out);

#ifdef __cplusplus
}
#endif
#endif /* S3GAZE_H */
