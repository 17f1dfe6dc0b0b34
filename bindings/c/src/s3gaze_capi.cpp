// SPDX-License-Identifier: MIT
// s3gaze_capi.cpp: the C API (bindings/c/include/s3gaze.h) over pipeline::pipeline<> and s3gaze::io.
//
// Built into one shared library with -fvisibility=hidden: only the S3GAZE_API functions are
// exported. Every entry point catches C++ exceptions (the io layer may throw std::bad_alloc)
// and checks its arguments before they reach the core, whose S3GAZE_ASSERTs are compiled in
// S3GAZE_ASSERT_MODE_HANDLER mode with the recording handler below.
//
// Streaming (per-agent queues): each agent's pushed audio is resampled to 16 kHz (its own
// audio::resampler, declared rate) and appended to its ring queue; the pipeline consumes the
// common prefix of all queues (the time every agent has reached), as long as the frame ring
// has room for what it releases. Everything is sized at creation / s3gaze_stream_reset().
#include "s3gaze.h"
#include "win32_compat.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <vector>

#include <s3gaze/audio/features.hpp>
#include <s3gaze/audio/resample.hpp>
#include <s3gaze/io/export_dispatch.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>
#include <s3gaze/pipeline/low_latency_config.hpp>
#include <s3gaze/pipeline/pipeline.hpp>
#include <s3gaze/version.hpp>

namespace {

using pipe_t = s3gaze::pipeline::pipeline<>;
using scene_t = pipe_t::scene_type;
using job_t = s3gaze::io::pipeline_job<pipe_t>;
using s3gaze::pipeline::agent_frame;
namespace io = s3gaze::io;

static_assert(sizeof(s3gaze_frame) == 60, "s3gaze_frame layout is part of the ABI");
static_assert(sizeof(s3gaze_feature_frame) == 134 * sizeof(float), "s3gaze_feature_frame layout is part of the ABI");
static_assert(S3GAZE_MAX_AGENTS == s3gaze::pipeline::k_agent_limit, "S3GAZE_MAX_AGENTS is the pipeline's agent limit");
static_assert(pipe_t::k_max_agents <= S3GAZE_MAX_AGENTS, "s3gaze_options.sample_rate has S3GAZE_MAX_AGENTS entries");
// s3gaze_options versions (s3gaze.h): the struct_size of each layout and the bytes of it that
// hold fields. Minor 2 ends with pad_tracks (its 4 bytes of tail padding are not a field).
constexpr std::uint32_t k_options_size_minor2 = 96;
constexpr std::size_t k_options_fields_minor2 = offsetof(s3gaze_options, pad_tracks) + sizeof(std::int32_t);
static_assert(offsetof(s3gaze_options, pad_tracks) == 88 && offsetof(s3gaze_options, face_scan) == 92,
              "s3gaze_options: the fields of minor 2 keep their offsets");
static_assert(sizeof(s3gaze_options) == 104 && sizeof(s3gaze_options) > k_options_size_minor2,
              "s3gaze_options: each minor that appends fields makes the struct larger");
bool options_size_known(std::uint32_t size) noexcept {
  return size == k_options_size_minor2 || size == sizeof(s3gaze_options);
}

// s3gaze_options.low_latency: pipeline<low_latency_config> (pipeline/low_latency_config.hpp),
// the same scene type and limits; the session holds one of the two and forwards to it.
using ll_pipe_t = s3gaze::pipeline::pipeline<s3gaze::pipeline::low_latency_config>;
static_assert(std::is_same<ll_pipe_t::scene_type, scene_t>::value, "the low-latency pipeline takes the same scene");
static_assert(ll_pipe_t::k_max_agents == pipe_t::k_max_agents, "the low-latency pipeline has the default's limits");

class any_pipe {
 public:
  void make(bool low_latency) {
    m_d.reset();
    m_l.reset();
    if (low_latency) m_l = std::make_unique<ll_pipe_t>();
    else m_d = std::make_unique<pipe_t>();
  }
  std::size_t latency_samples() const noexcept { return m_l ? ll_pipe_t::k_latency_samples : pipe_t::k_latency_samples; }
  template <class... A> auto init(A&&... a) noexcept { return m_l ? m_l->init(a...) : m_d->init(a...); }
  template <class... A> auto process(A&&... a) noexcept { return m_l ? m_l->process(a...) : m_d->process(a...); }
  template <class... A> auto finish(A&&... a) noexcept { return m_l ? m_l->finish(a...) : m_d->finish(a...); }
  template <class... A> auto run(A&&... a) noexcept { return m_l ? m_l->run(a...) : m_d->run(a...); }
  template <class... A> auto push_word(A&&... a) noexcept { return m_l ? m_l->push_word(a...) : m_d->push_word(a...); }
  template <class... A> auto push_tag(A&&... a) noexcept { return m_l ? m_l->push_tag(a...) : m_d->push_tag(a...); }
  template <class... A> auto set_agent_pose(A&&... a) noexcept { return m_l ? m_l->set_agent_pose(a...) : m_d->set_agent_pose(a...); }
  template <class... A> auto set_hotspot(A&&... a) noexcept { return m_l ? m_l->set_hotspot(a...) : m_d->set_hotspot(a...); }
  std::size_t frame_count(std::size_t n) const noexcept { return m_l ? m_l->frame_count(n) : m_d->frame_count(n); }
  std::size_t max_frames(std::size_t n) const noexcept { return m_l ? m_l->max_frames(n) : m_d->max_frames(n); }
  std::size_t frames_left() const noexcept { return m_l ? m_l->frames_left() : m_d->frames_left(); }
  double next_tag_time_s() const noexcept { return m_l ? m_l->next_tag_time_s() : m_d->next_tag_time_s(); }
  double next_scene_time_s() const noexcept { return m_l ? m_l->next_scene_time_s() : m_d->next_scene_time_s(); }
  const scene_t& scene() const noexcept { return m_l ? m_l->scene() : m_d->scene(); }
  const char* problem() const noexcept { return m_l ? m_l->problem() : m_d->problem(); }

 private:
  std::unique_ptr<pipe_t> m_d;
  std::unique_ptr<ll_pipe_t> m_l;
};

constexpr std::size_t k_err_size = 1024;
thread_local char g_err[k_err_size] = "";

// Formats into the thread's error buffer. vsnprintf with %s/%d/%zu/%g allocates nothing.
int fail(int code, const char* fmt, ...) noexcept {
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(g_err, k_err_size, fmt, ap);
  va_end(ap);
  return code;
}

int from_status(s3gaze::status s) noexcept {
  using s3gaze::status;
  switch (s) {
    case status::ok: return S3GAZE_OK;
    case status::invalid_argument: return S3GAZE_ERR_INVALID_ARGUMENT;
    case status::capacity_exceeded: return S3GAZE_ERR_CAPACITY;
    case status::not_initialized: return S3GAZE_ERR_STATE;
    case status::out_of_range: return S3GAZE_ERR_OUT_OF_RANGE;
    case status::non_finite: return S3GAZE_ERR_NON_FINITE;
    case status::parse_error: return S3GAZE_ERR_BAD_INPUT;
    case status::io_error: return S3GAZE_ERR_IO;
    case status::unsupported: return S3GAZE_ERR_INVALID_ARGUMENT;
    case status::internal: return S3GAZE_ERR_INTERNAL;
  }
  return S3GAZE_ERR_INTERNAL;
}

int fail_io(const io::error& e) noexcept {
  const std::string m = e.message();
  // A file that cannot be opened is an I/O error; anything inside a file is bad input.
  const bool open = e.problem.rfind("cannot open file", 0) == 0 || e.problem == "read error";
  return fail(open ? S3GAZE_ERR_IO : S3GAZE_ERR_BAD_INPUT, "%s", m.c_str());
}

// The core's assert handler inside the shared library: record, print; the core aborts after.
void record_assert(const char* cond, const char* msg, const char* file, int line) {
  std::snprintf(g_err, k_err_size, "s3gaze: internal assertion failed: %s (%s) at %s:%d", cond, msg, file, line);
  std::fprintf(stderr, "%s\n", g_err);
}
struct install_handler {
  install_handler() noexcept { s3gaze::set_assert_handler(&record_assert); }
} g_install_handler;

constexpr int k_min_rate = 4000, k_max_rate = 384000;
bool rate_ok(int r) noexcept { return r >= k_min_rate && r <= k_max_rate; }

s3gaze_frame to_c(const agent_frame& f) noexcept {
  s3gaze_frame c;
  for (int i = 0; i < 3; ++i) c.head[i] = f.head[i];
  for (int i = 0; i < 2; ++i) {
    c.eye_left[i] = f.eye_left[i];
    c.eye_right[i] = f.eye_right[i];
  }
  for (int i = 0; i < 3; ++i) c.look_at[i] = f.look_at[i];
  c.p_avert = f.p_avert;
  c.blink = f.blink;
  c.speech = f.speech;
  c.state = f.state;
  c.target = f.target;
  return c;
}
agent_frame from_c(const s3gaze_frame& c) noexcept {
  agent_frame f = s3gaze::pipeline::neutral_frame();
  for (int i = 0; i < 3; ++i) f.head[i] = c.head[i];
  for (int i = 0; i < 2; ++i) {
    f.eye_left[i] = c.eye_left[i];
    f.eye_right[i] = c.eye_right[i];
  }
  for (int i = 0; i < 3; ++i) f.look_at[i] = c.look_at[i];
  f.p_avert = c.p_avert;
  f.blink = c.blink;
  f.speech = c.speech;
  f.state = static_cast<std::uint8_t>(c.state);
  f.target = static_cast<std::int16_t>(c.target);
  s3gaze::pipeline::set_lids(f);
  return f;
}

// Resamples a whole track to 16 kHz exactly as io::read_wav_16k does.
std::vector<float> resample_whole(std::vector<float> x, int rate) {
  if (rate == 16000) return x;
  s3gaze::audio::resampler rs;
  if (rs.init(rate, 16000, s3gaze::default_allocator::instance()) != s3gaze::status::ok) return {};
  std::vector<float> out(rs.max_output(x.size()) + rs.max_output(rs.flush_input_samples()) + 16);
  std::size_t n = rs.process(s3gaze::span<const float>(x), s3gaze::span<float>(out));
  n += rs.flush(s3gaze::span<float>(out.data() + n, out.size() - n));
  out.resize(n);
  return out;
}

// How a session loads the media of a scene: io::load_pipeline_job's rules and messages, with
// the C API's switch for padding named. `allow_no_media`: scene JSON text may name no media
// (audio comes later, given to s3gaze_animate or pushed).
io::pipeline_load_options load_options(const s3gaze_options* o, bool allow_no_media) {
  io::pipeline_load_options lo;
  lo.pad_tracks = o && o->pad_tracks;
  lo.allow_no_media = allow_no_media;
  lo.pad_hint = "s3gaze_options.pad_tracks pads shorter tracks with silence";
  return lo;
}

// One agent's 16 kHz audio queue (a ring), its resampler and counters.
struct agent_queue {
  std::vector<float> buf;
  std::size_t head = 0, size = 0;
  int rate = 16000;
  std::unique_ptr<s3gaze::audio::resampler> rs;
  std::uint64_t reached = 0;  // samples ever queued (real + silence)
  std::uint64_t skip = 0;     // real samples still to drop (silence already stood in for them)
  std::uint64_t in = 0, filled = 0, dropped = 0;
  bool flushed = false;

  std::size_t free() const noexcept { return buf.size() - size; }
  void put(const float* x, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) buf[(head + size + i) % buf.size()] = x[i];
    size += n;
    reached += n;
  }
  void put_zeros(std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) buf[(head + size + i) % buf.size()] = 0.f;
    size += n;
    reached += n;
  }
  // Longest contiguous run at the front, at most n.
  std::size_t run(std::size_t n) const noexcept { return std::min({n, size, buf.size() - head}); }
  void pop(std::size_t n) noexcept {
    head = (head + n) % buf.size();
    size -= n;
  }
};

}  // namespace

struct s3gaze_session {
  job_t job;
  bool has_media = false;
  s3gaze_options opt{};
  double fps = 30.0;
  std::unique_ptr<any_pipe> pipe;
  std::vector<std::string> targets;
  std::vector<s3gaze_frame> owned;  // library-owned offline frames
  std::size_t n = 0;                // agents
  std::size_t tracks = 0;           // streamed tracks (1 in mixed mode)
  // streaming
  agent_queue q[pipe_t::k_max_agents];
  std::vector<s3gaze_frame> ring;   // frames * n
  std::size_t ring_frames = 0, ring_head = 0, ring_count = 0;
  std::vector<agent_frame> scratch;
  std::size_t scratch_frames = 0;
  bool streaming_ok = false, finished = false;
  std::uint64_t processed = 0, emitted = 0;

  s3gaze::pipeline::run_inputs inputs(std::size_t word_cap, std::size_t tag_cap) const {
    s3gaze::pipeline::run_inputs in;
    in.fps = fps;
    in.seed = opt.seed;
    in.face_scan.enabled = opt.face_scan != 0;
    in.mode = job.mode;
    for (std::size_t a = 0; a < job.words.size() && a < pipe_t::k_max_agents; ++a) in.words[a] = job.words[a];
    in.tags = job.tags;
    in.speech = job.speech;
    in.stream_word_capacity = word_cap;
    in.stream_tag_capacity = tag_cap;
    return in;
  }

  std::size_t ring_free() const noexcept { return ring_frames - ring_count; }
  void ring_put(const agent_frame* f, std::size_t frames) noexcept {
    for (std::size_t k = 0; k < frames; ++k) {
      s3gaze_frame* dst = ring.data() + ((ring_head + ring_count) % ring_frames) * n;
      for (std::size_t a = 0; a < n; ++a) dst[a] = to_c(f[k * n + a]);
      ++ring_count;
    }
    emitted += frames;
  }

  // Feeds the common prefix of the queues while the frame ring has room. Returns an error
  // code only for a pipeline failure (a bug).
  int drain() noexcept {
    constexpr std::size_t per_call = 160;  // one tick of audio per process() call
    for (;;) {
      std::size_t m = per_call;
      for (std::size_t a = 0; a < tracks; ++a) m = q[a].run(m);
      if (m == 0) return S3GAZE_OK;
      if (ring_free() < pipe->max_frames(m) || scratch_frames < pipe->max_frames(m)) return S3GAZE_OK;
      s3gaze::span<const float> blocks[pipe_t::k_max_agents];
      for (std::size_t a = 0; a < tracks; ++a) blocks[a] = s3gaze::span<const float>(q[a].buf.data() + q[a].head, m);
      const auto r = pipe->process(s3gaze::span<const s3gaze::span<const float>>(blocks, tracks),
                                   s3gaze::span<agent_frame>(scratch.data(), scratch_frames * n));
      if (!s3gaze::ok(r.st))
        return fail(S3GAZE_ERR_INTERNAL, "s3gaze: streaming pipeline failed: %s", s3gaze::to_string(r.st));
      for (std::size_t a = 0; a < tracks; ++a) q[a].pop(m);
      processed += m;
      ring_put(scratch.data(), r.frames);
    }
  }

  // S3GAZE_STALL_SILENCE: agents further than max_lag behind the leader are assumed silent.
  void fill_stalled() noexcept {
    if (opt.stall_rule != S3GAZE_STALL_SILENCE || tracks < 2) return;
    std::uint64_t lead = 0;
    for (std::size_t a = 0; a < tracks; ++a) lead = std::max(lead, q[a].reached);
    const std::uint64_t lag = static_cast<std::uint64_t>(opt.max_lag_seconds * 16000.0);
    for (std::size_t a = 0; a < tracks; ++a) {
      if (q[a].reached + lag >= lead) continue;
      const std::size_t want = static_cast<std::size_t>(lead - lag - q[a].reached);
      const std::size_t k = std::min(want, q[a].free());
      q[a].put_zeros(k);
      q[a].skip += k;
      q[a].filled += k;
    }
  }

  // Appends 16 kHz samples of agent a (after dropping those silence stood in for).
  void enqueue(std::size_t a, const float* x, std::size_t k) noexcept {
    q[a].in += k;
    const std::size_t d = static_cast<std::size_t>(std::min<std::uint64_t>(q[a].skip, k));
    q[a].skip -= d;
    q[a].dropped += d;
    q[a].put(x + d, k - d);
  }

  template <class T>
  int push(std::size_t a, const T* x, std::size_t count, int rate) noexcept {
    if (!streaming_ok) return fail(S3GAZE_ERR_STATE, "s3gaze_push: the session has no stream (s3gaze_stream_reset failed?)");
    if (finished) return fail(S3GAZE_ERR_STATE, "s3gaze_push: the stream is finished; call s3gaze_stream_reset to start another");
    if (a >= tracks)
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push: agent %zu out of range (the stream has %zu track%s)", a, tracks,
                  tracks == 1 ? "" : "s");
    if (count > 0 && !x) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push: samples is NULL");
    if (rate != q[a].rate)
      return fail(S3GAZE_ERR_INVALID_ARGUMENT,
                  "s3gaze_push: agent %zu pushes at %d Hz but its stream was declared at %d Hz "
                  "(s3gaze_options.sample_rate[%zu])",
                  a, rate, q[a].rate, a);
    if constexpr (std::is_same<T, float>::value) {
      for (std::size_t i = 0; i < count; ++i)
        if (!std::isfinite(x[i]))
          return fail(S3GAZE_ERR_NON_FINITE, "s3gaze_push: agent %zu sample %zu is not finite", a, i);
    }
    const std::size_t need = q[a].rs ? q[a].rs->max_output(count) + 8 : count;
    if (q[a].free() < need) {
      if (int e = drain(); e != S3GAZE_OK) return e;
      if (q[a].free() < need)
        return fail(S3GAZE_ERR_QUEUE_FULL,
                    "s3gaze_push: agent %zu's queue is full (%zu of %zu samples queued): %s", a, q[a].size,
                    q[a].buf.size(),
                    ring_free() < pipe->max_frames(160) ? "pull the ready frames"
                                                        : "the other agents' audio has not reached this time yet");
    }
    constexpr std::size_t k_chunk = 256;
    float in[k_chunk];
    float out[2048];
    for (std::size_t off = 0; off < count; off += k_chunk) {
      const std::size_t m = std::min(k_chunk, count - off);
      const float* src;
      if constexpr (std::is_same<T, float>::value) {
        src = x + off;
      } else {
        for (std::size_t i = 0; i < m; ++i) in[i] = static_cast<float>(static_cast<double>(x[off + i]) / 32768.0);
        src = in;
      }
      if (q[a].rs) {
        const std::size_t k = q[a].rs->process(s3gaze::span<const float>(src, m), s3gaze::span<float>(out, 2048));
        enqueue(a, out, k);
      } else {
        enqueue(a, src, m);
      }
    }
    fill_stalled();
    return drain();
  }

  int finish() noexcept {
    if (!streaming_ok) return fail(S3GAZE_ERR_STATE, "s3gaze_stream_finish: the session has no stream");
    if (finished) return S3GAZE_OK;
    // 1. Resampler tails.
    for (std::size_t a = 0; a < tracks; ++a) {
      if (!q[a].rs || q[a].flushed) continue;
      float out[2048];
      const std::size_t need = q[a].rs->max_output(q[a].rs->flush_input_samples()) + 8;
      if (need > 2048) return fail(S3GAZE_ERR_INTERNAL, "s3gaze_stream_finish: resampler tail too long");
      if (q[a].free() < need) {
        if (int e = drain(); e != S3GAZE_OK) return e;
        if (q[a].free() < need)
          return fail(S3GAZE_ERR_QUEUE_FULL, "s3gaze_stream_finish: pull the ready frames, then call it again");
      }
      const std::size_t k = q[a].rs->flush(s3gaze::span<float>(out, 2048));
      q[a].flushed = true;
      enqueue(a, out, k);
    }
    // 2. Pad every track to the longest with silence and feed everything.
    std::uint64_t lead = 0;
    for (std::size_t a = 0; a < tracks; ++a) lead = std::max(lead, q[a].reached);
    for (;;) {
      bool done = true;
      for (std::size_t a = 0; a < tracks; ++a) {
        const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(lead - q[a].reached, q[a].free()));
        q[a].put_zeros(k);
        q[a].filled += k;
        done = done && q[a].reached == lead;
      }
      const std::uint64_t before = processed;
      if (int e = drain(); e != S3GAZE_OK) return e;
      bool empty = true;
      for (std::size_t a = 0; a < tracks; ++a) empty = empty && q[a].size == 0;
      if (done && empty) break;
      if (processed == before)
        return fail(S3GAZE_ERR_QUEUE_FULL, "s3gaze_stream_finish: pull the ready frames, then call it again");
    }
    // 3. The pipeline's tail.
    const std::size_t left = pipe->frames_left();
    if (left > scratch_frames) return fail(S3GAZE_ERR_INTERNAL, "s3gaze_stream_finish: %zu frames left > scratch", left);
    if (ring_free() < left)
      return fail(S3GAZE_ERR_QUEUE_FULL, "s3gaze_stream_finish: pull the ready frames, then call it again");
    const auto r = pipe->finish(s3gaze::span<agent_frame>(scratch.data(), scratch_frames * n));
    if (!s3gaze::ok(r.st)) return fail(S3GAZE_ERR_INTERNAL, "s3gaze_stream_finish: pipeline failed: %s", s3gaze::to_string(r.st));
    ring_put(scratch.data(), r.frames);
    finished = true;
    return S3GAZE_OK;
  }

  // (Re)starts the stream: pipeline init (allocates), queues and frame ring.
  int reset_stream() {
    streaming_ok = false;
    finished = false;
    const auto st = pipe->init(job.scene.scene, inputs(opt.word_capacity, opt.tag_capacity));
    if (!s3gaze::ok(st))
      return fail(from_status(st), "%s: pipeline set-up failed: %s", job.scene.path.c_str(), s3gaze::to_string(st));
    const std::size_t qcap = static_cast<std::size_t>(std::ceil(opt.queue_seconds * 16000.0)) + 4096;
    for (std::size_t a = 0; a < tracks; ++a) {
      agent_queue& aq = q[a];
      aq.rate = opt.sample_rate[a] == 0 ? 16000 : opt.sample_rate[a];
      if (aq.buf.size() != qcap) aq.buf.assign(qcap, 0.f);
      aq.head = aq.size = 0;
      aq.reached = aq.skip = aq.in = aq.filled = aq.dropped = 0;
      aq.flushed = false;
      if (aq.rate != 16000) {
        if (!aq.rs) aq.rs = std::make_unique<s3gaze::audio::resampler>();
        if (aq.rs->init(aq.rate, 16000, s3gaze::default_allocator::instance()) != s3gaze::status::ok)
          return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze: cannot resample from %d Hz", aq.rate);
      } else {
        aq.rs.reset();
      }
    }
    ring_frames = pipe->frame_count(qcap + pipe->latency_samples() + 4 * 160) + pipe->max_frames(160) + 8;
    ring.assign(ring_frames * n, s3gaze_frame{});
    ring_head = ring_count = 0;
    scratch_frames = std::max(pipe->max_frames(160), pipe->frame_count(pipe->latency_samples() + 4 * 160) + 4);
    scratch.assign(scratch_frames * n, s3gaze::pipeline::neutral_frame());
    processed = emitted = 0;
    streaming_ok = true;
    return S3GAZE_OK;
  }
};

namespace {

#define S3GAZE_GUARD_BEGIN try {
#define S3GAZE_GUARD_END                                                                      \
  }                                                                                          \
  catch (const std::bad_alloc&) {                                                            \
    return fail(S3GAZE_ERR_NO_MEMORY, "s3gaze: out of memory");                              \
  }                                                                                          \
  catch (const std::exception& e) {                                                          \
    return fail(S3GAZE_ERR_INTERNAL, "s3gaze: internal error: %s", e.what());               \
  }                                                                                          \
  catch (...) {                                                                              \
    return fail(S3GAZE_ERR_INTERNAL, "s3gaze: internal error");                              \
  }

// The caller's options as the current layout: its fields (struct_size says which it has; nothing
// past them is read), the defaults for the rest. Call after check_options_size.
s3gaze_options full_options(const s3gaze_options* o) noexcept {
  s3gaze_options r;
  s3gaze_options_init_sized(&r, sizeof r);
  if (!o) return r;
  std::memcpy(&r, o, o->struct_size == sizeof r ? sizeof r : k_options_fields_minor2);
  r.struct_size = sizeof r;
  return r;
}

int check_options_size(const s3gaze_options* o) noexcept {
  if (!o || options_size_known(o->struct_size)) return S3GAZE_OK;
  return fail(S3GAZE_ERR_INVALID_ARGUMENT,
              "s3gaze_options.struct_size is %u, expected %zu or an earlier minor's %u (initialise it with "
              "s3gaze_options_init)",
              o->struct_size, sizeof(s3gaze_options), k_options_size_minor2);
}

// Checks the values of full options (full_options).
int check_options(const s3gaze_options* o) noexcept {
  if (!(o->fps >= 0.0 && o->fps <= 1000.0)) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options.fps %g is not in [0, 1000]", o->fps);
  for (int a = 0; a < S3GAZE_MAX_AGENTS; ++a)
    if (o->sample_rate[a] != 0 && !rate_ok(o->sample_rate[a]))
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options.sample_rate[%d] %d is not in [%d, %d]", a, o->sample_rate[a],
                  k_min_rate, k_max_rate);
  if (!(o->queue_seconds >= 0.05 && o->queue_seconds <= 600.0))
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options.queue_seconds %g is not in [0.05, 600]", o->queue_seconds);
  if (o->stall_rule != S3GAZE_STALL_WAIT && o->stall_rule != S3GAZE_STALL_SILENCE)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options.stall_rule %d is not a s3gaze_stall_rule", o->stall_rule);
  if (!(o->max_lag_seconds >= 0.0 && o->max_lag_seconds < o->queue_seconds))
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options.max_lag_seconds %g is not in [0, queue_seconds = %g)",
                o->max_lag_seconds, o->queue_seconds);
  if (o->word_capacity > 1000000u || o->tag_capacity > 1000000u)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options: word/tag capacity above 1000000");
  if (o->face_scan != 0 && o->face_scan != 1)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options.face_scan %d is neither 1 (on, the default) nor 0 (off)",
                o->face_scan);
  if (o->low_latency != 0 && o->low_latency != 1)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options.low_latency %d is not 0 or 1", o->low_latency);
  return S3GAZE_OK;
}

// Finishes a session around a loaded job.
int make_session(job_t job, bool has_media, const s3gaze_options& o, s3gaze_session** out) {
  auto s = std::make_unique<s3gaze_session>();
  s->opt = o;
  s->job = std::move(job);
  s->has_media = has_media;
  s->fps = s->opt.fps > 0 ? s->opt.fps : s->job.scene.fps;
  s->n = s->job.scene.scene.agents.size();
  s->tracks = s->job.mode == s3gaze::pipeline::audio_mode::mixed ? 1 : s->n;
  if (s->job.words.size() < s->n) s->job.words.resize(s->n);
  if (s->job.scene.media.size() < s->n) s->job.scene.media.resize(s->n);
  for (std::size_t a = 0; a < s->n; ++a) s->targets.push_back(s->job.scene.scene.agents[a].name.c_str());
  for (std::size_t h = 0; h < s->job.scene.scene.hotspots.size(); ++h)
    s->targets.push_back(s->job.scene.scene.hotspots[h].name.c_str());
  s->pipe = std::make_unique<any_pipe>();
  s->pipe->make(s->opt.low_latency != 0);
  if (int e = s->reset_stream(); e != S3GAZE_OK) return e;
  *out = s.release();
  return S3GAZE_OK;
}

}  // namespace

extern "C" {

S3GAZE_API uint32_t s3gaze_abi_version(void) { return S3GAZE_ABI_VERSION; }
S3GAZE_API uint32_t s3gaze_abi_minor(void) { return S3GAZE_ABI_MINOR; }
S3GAZE_API int s3gaze_frame_lids(const s3gaze_frame* frame, float lids[2]) {
  if (!frame || !lids) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_frame_lids: NULL frame or lids");
  lids[0] = s3gaze::motion::upper_lid_closure(frame->eye_left[0], frame->blink);
  lids[1] = s3gaze::motion::upper_lid_closure(frame->eye_right[0], frame->blink);
  return S3GAZE_OK;
}
S3GAZE_API const char* s3gaze_version(void) { return S3GAZE_VERSION_STRING; }
S3GAZE_API const char* s3gaze_last_error(void) { return g_err; }
S3GAZE_API const char* s3gaze_status_name(int st) {
  switch (st) {
    case S3GAZE_OK: return "ok";
    case S3GAZE_ERR_INVALID_ARGUMENT: return "invalid argument";
    case S3GAZE_ERR_BAD_INPUT: return "bad input";
    case S3GAZE_ERR_IO: return "i/o error";
    case S3GAZE_ERR_CAPACITY: return "capacity exceeded";
    case S3GAZE_ERR_QUEUE_FULL: return "queue full";
    case S3GAZE_ERR_NON_FINITE: return "non-finite value";
    case S3GAZE_ERR_OUT_OF_RANGE: return "out of range";
    case S3GAZE_ERR_STATE: return "wrong state";
    case S3GAZE_ERR_NO_MEMORY: return "out of memory";
    case S3GAZE_ERR_INTERNAL: return "internal error";
    default: return "unknown status";
  }
}
S3GAZE_API uint32_t s3gaze_max_agents(void) { return static_cast<uint32_t>(pipe_t::k_max_agents); }
S3GAZE_API uint32_t s3gaze_max_hotspots(void) { return static_cast<uint32_t>(scene_t::k_max_hotspots); }
S3GAZE_API uint32_t s3gaze_max_hotspot_keys(void) { return static_cast<uint32_t>(scene_t::k_max_keys); }
S3GAZE_API double s3gaze_latency_seconds(void) { return static_cast<double>(pipe_t::k_latency_samples) / 16000.0; }
S3GAZE_API double s3gaze_session_latency_seconds(const s3gaze_session* s) {
  return s ? static_cast<double>(s->pipe->latency_samples()) / 16000.0 : 0.0;
}

S3GAZE_API int s3gaze_options_init_sized(s3gaze_options* o, uint32_t size) {
  if (!o) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options_init_sized: options is NULL");
  if (!options_size_known(size))
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_options_init_sized: size %u is not a s3gaze_options layout (%zu or %u)",
                size, sizeof(s3gaze_options), k_options_size_minor2);
  s3gaze_options d;
  std::memset(&d, 0, sizeof d);
  d.struct_size = size;
  d.fps = 0.0;
  d.seed = 1;
  d.queue_seconds = 4.0;
  d.stall_rule = S3GAZE_STALL_WAIT;
  d.max_lag_seconds = 0.5;
  d.word_capacity = 4096;
  d.tag_capacity = 256;
  d.pad_tracks = 0;
  d.face_scan = 1;
  d.low_latency = 0;
  // An older layout: its fields only (the bytes after them are padding the caller's struct
  // may not even have).
  std::memcpy(o, &d, size == sizeof d ? sizeof d : k_options_fields_minor2);
  return S3GAZE_OK;
}

S3GAZE_API void(s3gaze_options_init)(s3gaze_options* o) {
  if (o) {
    std::memset(o, 0, k_options_size_minor2);
    (void)s3gaze_options_init_sized(o, k_options_size_minor2);
  }
}

S3GAZE_API int s3gaze_session_open(const char* path, const s3gaze_options* o, s3gaze_session** out) {
  g_err[0] = '\0';
  if (!path || !out) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_session_open: path and out must not be NULL");
  *out = nullptr;
  if (int e = check_options_size(o); e != S3GAZE_OK) return e;
  const s3gaze_options opt = full_options(o);
  if (int e = check_options(&opt); e != S3GAZE_OK) return e;
  S3GAZE_GUARD_BEGIN
  auto job = io::load_pipeline_job<pipe_t>(path, load_options(&opt, false));
  if (!job) return fail_io(job.err());
  const bool media = !job->tracks.empty();
  return make_session(std::move(*job), media, opt, out);
  S3GAZE_GUARD_END
}

S3GAZE_API int s3gaze_session_from_json(const char* text, const char* base_dir, const char* name,
                                        const s3gaze_options* o, s3gaze_session** out) {
  g_err[0] = '\0';
  if (!text || !out) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_session_from_json: text and out must not be NULL");
  *out = nullptr;
  if (int e = check_options_size(o); e != S3GAZE_OK) return e;
  const s3gaze_options opt = full_options(o);
  if (int e = check_options(&opt); e != S3GAZE_OK) return e;
  S3GAZE_GUARD_BEGIN
  std::string file = name && *name ? name : "<scene>";
  if (base_dir && *base_dir) file = std::string(base_dir) + "/" + file;
  auto sf = io::parse_scene<scene_t>(text, file);
  if (!sf) return fail_io(sf.err());
  auto job = io::load_pipeline_job<pipe_t>(std::move(*sf), load_options(&opt, true));
  if (!job) return fail_io(job.err());
  const bool media = !job->tracks.empty();
  return make_session(std::move(*job), media, opt, out);
  S3GAZE_GUARD_END
}

S3GAZE_API int s3gaze_session_from_structs(const s3gaze_agent_desc* agents, size_t agent_count,
                                           const s3gaze_hotspot_desc* hotspots, size_t hotspot_count,
                                           const s3gaze_options* o, s3gaze_session** out) {
  g_err[0] = '\0';
  if (!out) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_session_from_structs: out is NULL");
  *out = nullptr;
  if (int e = check_options_size(o); e != S3GAZE_OK) return e;
  const s3gaze_options opt = full_options(o);
  if (int e = check_options(&opt); e != S3GAZE_OK) return e;
  if (!agents || agent_count == 0) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_session_from_structs: no agents");
  if (agent_count > pipe_t::k_max_agents)
    return fail(S3GAZE_ERR_CAPACITY, "s3gaze_session_from_structs: %zu agents, at most %zu", agent_count, pipe_t::k_max_agents);
  if (hotspot_count > 0 && !hotspots) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_session_from_structs: hotspots is NULL");
  if (hotspot_count > scene_t::k_max_hotspots)
    return fail(S3GAZE_ERR_CAPACITY, "s3gaze_session_from_structs: %zu hotspots, at most %zu", hotspot_count, scene_t::k_max_hotspots);
  S3GAZE_GUARD_BEGIN
  job_t job;
  scene_t& sc = job.scene.scene;
  for (std::size_t i = 0; i < agent_count; ++i) {
    const s3gaze_agent_desc& d = agents[i];
    if (!d.name || !*d.name || std::strlen(d.name) >= s3gaze::gaze::fixed_name::k_capacity)
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "agents[%zu].name: missing or longer than 31 bytes", i);
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(d.position[k]) || !std::isfinite(d.facing[k]))
        return fail(S3GAZE_ERR_NON_FINITE, "agents[%zu] (%s): position/facing is not finite", i, d.name);
    if (d.partner < -1 || d.partner >= static_cast<int32_t>(agent_count) || d.partner == static_cast<int32_t>(i))
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "agents[%zu] (%s): partner %d is not another agent's index or -1", i, d.name, d.partner);
    if (!(d.aversion_frequency >= 0.f && d.aversion_frequency < 1e6f) || !(d.aversion_amplitude >= 0.f && d.aversion_amplitude < 1e6f))
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "agents[%zu] (%s): aversion_frequency/amplitude must be finite and >= 0", i, d.name);
    if (std::fabs(d.facing[0]) + std::fabs(d.facing[2]) < 1e-6f)
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "agents[%zu] (%s): facing has no horizontal part", i, d.name);
    s3gaze::gaze::agent g;
    g.name = s3gaze::gaze::fixed_name(d.name);
    g.position = s3gaze::vec3(d.position[0], d.position[1], d.position[2]);
    g.facing = s3gaze::vec3(d.facing[0], d.facing[1], d.facing[2]);
    g.initial_partner = d.partner;
    g.style.aversion_frequency = d.aversion_frequency;
    g.style.aversion_amplitude = d.aversion_amplitude;
    for (std::size_t j = 0; j < i; ++j)
      if (sc.agents[j].name == g.name) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "agents[%zu]: name '%s' is used twice", i, d.name);
    sc.agents.push_back(g);
  }
  for (std::size_t i = 0; i < hotspot_count; ++i) {
    const s3gaze_hotspot_desc& d = hotspots[i];
    if (!d.name || !*d.name || std::strlen(d.name) >= s3gaze::gaze::fixed_name::k_capacity)
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "hotspots[%zu].name: missing or longer than 31 bytes", i);
    if (d.key_count == 0 || !d.keys) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "hotspots[%zu] (%s): no keys", i, d.name);
    if (d.key_count > scene_t::k_max_keys)
      return fail(S3GAZE_ERR_CAPACITY, "hotspots[%zu] (%s): %zu keys, at most %zu (resample the path)", i, d.name, d.key_count,
                  scene_t::k_max_keys);
    scene_t::hotspot_type h;
    h.name = s3gaze::gaze::fixed_name(d.name);
    for (std::size_t k = 0; k < d.key_count; ++k) {
      const s3gaze_hotspot_key& key = d.keys[k];
      if (!std::isfinite(key.t) || !std::isfinite(key.position[0]) || !std::isfinite(key.position[1]) ||
          !std::isfinite(key.position[2]) || !std::isfinite(key.salience))
        return fail(S3GAZE_ERR_NON_FINITE, "hotspots[%zu] (%s) key %zu: not finite", i, d.name, k);
      if (key.salience < 0.f || key.salience > 1.f)
        return fail(S3GAZE_ERR_OUT_OF_RANGE, "hotspots[%zu] (%s) key %zu: salience %g is not in [0, 1]", i, d.name, k, key.salience);
      if (k > 0 && key.t < d.keys[k - 1].t)
        return fail(S3GAZE_ERR_OUT_OF_RANGE, "hotspots[%zu] (%s) key %zu: time %g goes backwards", i, d.name, k, key.t);
      s3gaze::gaze::hotspot_key hk;
      hk.t_s = key.t;
      hk.position = s3gaze::vec3(key.position[0], key.position[1], key.position[2]);
      hk.salience = key.salience;
      h.keys.push_back(hk);
    }
    for (std::size_t j = 0; j < i; ++j)
      if (sc.hotspots[j].name == h.name) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "hotspots[%zu]: name '%s' is used twice", i, d.name);
    sc.hotspots.push_back(h);
  }
  if (auto st = sc.validate(); !s3gaze::ok(st)) return fail(from_status(st), "s3gaze_session_from_structs: invalid scene: %s", s3gaze::to_string(st));
  job.scene.path = "<structs>";
  job.scene.fps = 30.0;
  job.scene.media.resize(agent_count);
  job.words.resize(agent_count);
  return make_session(std::move(job), false, opt, out);
  S3GAZE_GUARD_END
}

S3GAZE_API void s3gaze_session_close(s3gaze_session* s) { delete s; }

S3GAZE_API size_t s3gaze_agent_count(const s3gaze_session* s) { return s ? s->n : 0; }
S3GAZE_API double s3gaze_fps(const s3gaze_session* s) { return s ? s->fps : 0.0; }
S3GAZE_API const char* s3gaze_agent_name(const s3gaze_session* s, size_t a) {
  return s && a < s->n ? s->job.scene.scene.agents[a].name.c_str() : nullptr;
}
S3GAZE_API size_t s3gaze_target_count(const s3gaze_session* s) { return s ? s->targets.size() : 0; }
S3GAZE_API const char* s3gaze_target_name(const s3gaze_session* s, size_t i) {
  return s && i < s->targets.size() ? s->targets[i].c_str() : nullptr;
}
S3GAZE_API size_t s3gaze_media_samples(const s3gaze_session* s) { return s && s->has_media ? s->job.samples : 0; }

S3GAZE_API size_t s3gaze_frame_count_for(const s3gaze_session* s, size_t samples, int32_t rate) {
  if (!s || !rate_ok(rate)) return 0;
  const std::size_t n16 = rate == 16000 ? samples
                                        : static_cast<std::size_t>(std::ceil(static_cast<double>(samples) * 16000.0 / rate));
  return s->pipe->frame_count(n16);
}

S3GAZE_API int s3gaze_animate(s3gaze_session* s, const s3gaze_audio* audio, s3gaze_frame* out, size_t cap,
                              size_t* frames_out) {
  if (!s) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_animate: session is NULL");
  if (frames_out) *frames_out = 0;
  S3GAZE_GUARD_BEGIN
  std::vector<std::vector<float>> own;
  std::vector<s3gaze::span<const float>> tr(s->tracks);
  std::size_t samples = 0;
  if (!audio) {
    if (!s->has_media)
      return fail(S3GAZE_ERR_STATE, "s3gaze_animate: the scene loaded no audio; pass an s3gaze_audio (%s)", s->job.scene.path.c_str());
    samples = s->job.samples;
    for (std::size_t a = 0; a < s->tracks; ++a) tr[a] = s3gaze::span<const float>(s->job.tracks[a].data(), samples);
  } else {
    if (!audio->tracks) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_animate: audio->tracks is NULL");
    if (!rate_ok(audio->sample_rate))
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_animate: sample_rate %d is not in [%d, %d]", audio->sample_rate, k_min_rate, k_max_rate);
    if (audio->sample_format != S3GAZE_SAMPLES_F32 && audio->sample_format != S3GAZE_SAMPLES_I16)
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_animate: sample_format %d is neither F32 nor I16", audio->sample_format);
    if (audio->samples == 0) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_animate: no samples");
    own.resize(s->tracks);
    for (std::size_t a = 0; a < s->tracks; ++a) {
      if (!audio->tracks[a]) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_animate: track %zu is NULL", a);
      std::vector<float> x(audio->samples);
      if (audio->sample_format == S3GAZE_SAMPLES_F32) {
        const float* p = static_cast<const float*>(audio->tracks[a]);
        for (std::size_t i = 0; i < audio->samples; ++i) {
          if (!std::isfinite(p[i])) return fail(S3GAZE_ERR_NON_FINITE, "s3gaze_animate: track %zu sample %zu is not finite", a, i);
          x[i] = p[i];
        }
      } else {
        const int16_t* p = static_cast<const int16_t*>(audio->tracks[a]);
        for (std::size_t i = 0; i < audio->samples; ++i) x[i] = static_cast<float>(static_cast<double>(p[i]) / 32768.0);
      }
      own[a] = resample_whole(std::move(x), audio->sample_rate);
      if (own[a].empty()) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_animate: cannot resample from %d Hz", audio->sample_rate);
    }
    samples = own[0].size();
    for (std::size_t a = 0; a < s->tracks; ++a) tr[a] = s3gaze::span<const float>(own[a].data(), samples);
  }
  s->streaming_ok = false;  // the pipeline is re-initialised below
  const auto st = s->pipe->init(s->job.scene.scene, s->inputs(0, 0));
  if (!s3gaze::ok(st)) return fail(from_status(st), "%s: pipeline set-up failed: %s", s->job.scene.path.c_str(), s3gaze::to_string(st));
  const std::size_t frames = s->pipe->frame_count(samples);
  if (out && cap < frames)
    return fail(S3GAZE_ERR_CAPACITY, "s3gaze_animate: out holds %zu frames, %zu needed (s3gaze_frame_count_for)", cap, frames);
  std::vector<agent_frame> f(frames * s->n);
  const auto r = s->pipe->run(s3gaze::span<const s3gaze::span<const float>>(tr.data(), s->tracks), f);
  if (!s3gaze::ok(r.st)) return fail(from_status(r.st), "%s: pipeline failed: %s", s->job.scene.path.c_str(), s3gaze::to_string(r.st));
  s3gaze_frame* dst = out;
  if (!out) {
    s->owned.assign(r.frames * s->n, s3gaze_frame{});
    dst = s->owned.data();
  }
  for (std::size_t i = 0; i < r.frames * s->n; ++i) dst[i] = to_c(f[i]);
  if (frames_out) *frames_out = r.frames;
  return s->reset_stream();
  S3GAZE_GUARD_END
}

S3GAZE_API int s3gaze_frames(const s3gaze_session* s, const s3gaze_frame** frames, size_t* count) {
  if (!s || !frames || !count) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_frames: NULL argument");
  *frames = s->owned.data();
  *count = s->n ? s->owned.size() / s->n : 0;
  return S3GAZE_OK;
}

S3GAZE_API int s3gaze_stream_reset(s3gaze_session* s) {
  if (!s) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_stream_reset: session is NULL");
  S3GAZE_GUARD_BEGIN
  return s->reset_stream();
  S3GAZE_GUARD_END
}

S3GAZE_API int s3gaze_push_f32(s3gaze_session* s, size_t agent, const float* x, size_t n, int32_t rate) {
  if (!s) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_f32: session is NULL");
  return s->push(agent, x, n, rate);
}
S3GAZE_API int s3gaze_push_i16(s3gaze_session* s, size_t agent, const int16_t* x, size_t n, int32_t rate) {
  if (!s) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_i16: session is NULL");
  return s->push(agent, x, n, rate);
}

S3GAZE_API int s3gaze_push_word(s3gaze_session* s, size_t agent, double start_s, double end_s, int ends_sentence) {
  if (!s || !s->streaming_ok || s->finished)
    return fail(s ? S3GAZE_ERR_STATE : S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_word: no stream in progress");
  if (agent >= s->n) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_word: agent %zu out of range (%zu agents)", agent, s->n);
  s3gaze::pipeline::timed_word w;
  w.start_s = start_s;
  w.end_s = end_s;
  w.ends_sentence = ends_sentence != 0;
  const auto st = s->pipe->push_word(agent, w);
  if (!s3gaze::ok(st))
    return fail(from_status(st), "s3gaze_push_word: agent %zu word [%g, %g] s refused: %s%s", agent, start_s, end_s,
                s3gaze::to_string(st),
                st == s3gaze::status::out_of_range ? " (end before start, or starts before the previous word)"
                : st == s3gaze::status::capacity_exceeded ? " (s3gaze_options.word_capacity)"
                                                           : "");
  return S3GAZE_OK;
}

S3GAZE_API int s3gaze_push_tag(s3gaze_session* s, const s3gaze_tag* t) {
  if (!s || !t) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_tag: NULL argument");
  if (!s->streaming_ok || s->finished) return fail(S3GAZE_ERR_STATE, "s3gaze_push_tag: no stream in progress");
  if (t->kind < 0 || t->kind >= static_cast<int32_t>(s3gaze::gaze::k_tag_kind_count))
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_tag: kind %d is not a s3gaze_tag_kind", t->kind);
  if (t->agent < 0 || static_cast<std::size_t>(t->agent) >= s->n)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_tag: agent %d out of range (%zu agents)", t->agent, s->n);
  if (!std::isfinite(t->amplitude_deg) || !std::isfinite(t->duration_s) || t->duration_s < 0.f)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_push_tag: amplitude/duration must be finite (duration >= 0)");
  s3gaze::pipeline::tag_span g;
  g.kind = static_cast<s3gaze::gaze::tag_kind>(t->kind);
  g.agent = t->agent;
  g.target_hotspot = t->target_hotspot;
  g.target_agent = t->target_agent;
  g.start_s = t->start_s;
  g.end_s = t->end_s;
  if (t->amplitude_deg != 0.f) g.attributes.push_back({s3gaze::gaze::fixed_name("amp"), t->amplitude_deg});
  if (t->duration_s != 0.f) g.attributes.push_back({s3gaze::gaze::fixed_name("dur"), t->duration_s});
  const auto st = s->pipe->push_tag(g);
  if (!s3gaze::ok(st))
    return fail(from_status(st), "s3gaze_push_tag: %s tag of agent %d at %g s refused: %s%s", s3gaze::gaze::tag_name(g.kind),
                t->agent, t->start_s, s3gaze::to_string(st),
                st == s3gaze::status::out_of_range ? " (its start is already decided, see s3gaze_next_tag_time, or a bad target)" : "");
  return S3GAZE_OK;
}

S3GAZE_API double s3gaze_next_tag_time(const s3gaze_session* s) { return s ? s->pipe->next_tag_time_s() : 0.0; }

namespace {
const char* scene_key_problem(s3gaze::status st) noexcept {
  switch (st) {
    case s3gaze::status::out_of_range: return " (time going backwards: before the item's last key or s3gaze_next_scene_time())";
    case s3gaze::status::capacity_exceeded: return " (the key list is full: s3gaze_max_hotspot_keys() keys pending)";
    case s3gaze::status::invalid_argument: return " (zero facing)";
    default: return "";
  }
}
}  // namespace

S3GAZE_API int s3gaze_set_agent_pose(s3gaze_session* s, size_t agent, double t, const float position[3],
                                     const float facing[3]) {
  if (!s || !position || !facing) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_set_agent_pose: NULL argument");
  if (!s->streaming_ok || s->finished) return fail(S3GAZE_ERR_STATE, "s3gaze_set_agent_pose: no stream in progress");
  if (agent >= s->n)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_set_agent_pose: unknown agent %zu (%zu agents)", agent, s->n);
  const s3gaze::vec3 p(position[0], position[1], position[2]), f(facing[0], facing[1], facing[2]);
  const auto st = s->pipe->set_agent_pose(agent, t, p, f);
  if (!s3gaze::ok(st))
    return fail(from_status(st), "s3gaze_set_agent_pose: agent %zu at %g s refused: %s%s", agent, t, s3gaze::to_string(st),
                scene_key_problem(st));
  return S3GAZE_OK;
}

S3GAZE_API int s3gaze_set_hotspot(s3gaze_session* s, size_t hotspot, double t, const float position[3], float salience) {
  if (!s) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_set_hotspot: NULL session");
  if (!s->streaming_ok || s->finished) return fail(S3GAZE_ERR_STATE, "s3gaze_set_hotspot: no stream in progress");
  const std::size_t nh = s->pipe->scene().hotspots.size();
  if (hotspot >= nh)
    return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_set_hotspot: unknown hotspot %zu (%zu hotspots)", hotspot, nh);
  if (salience > 1.f)
    return fail(S3GAZE_ERR_OUT_OF_RANGE, "s3gaze_set_hotspot: hotspot %zu: salience %g above 1", hotspot, (double)salience);
  s3gaze::vec3 p;
  if (position) p = s3gaze::vec3(position[0], position[1], position[2]);
  const auto st = s->pipe->set_hotspot(hotspot, t, position ? &p : nullptr, salience);
  if (!s3gaze::ok(st))
    return fail(from_status(st), "s3gaze_set_hotspot: hotspot %zu at %g s refused: %s%s", hotspot, t, s3gaze::to_string(st),
                st == s3gaze::status::invalid_argument ? "" : scene_key_problem(st));
  return S3GAZE_OK;
}

S3GAZE_API double s3gaze_next_scene_time(const s3gaze_session* s) { return s ? s->pipe->next_scene_time_s() : 0.0; }

S3GAZE_API int s3gaze_pull(s3gaze_session* s, s3gaze_frame* out, size_t max_frames, size_t* frames_out) {
  if (!s || !frames_out || (!out && max_frames > 0)) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_pull: NULL argument");
  const std::size_t k = std::min(max_frames, s->ring_count);
  for (std::size_t i = 0; i < k; ++i) {
    const s3gaze_frame* src = s->ring.data() + ((s->ring_head + i) % s->ring_frames) * s->n;
    std::memcpy(out + i * s->n, src, sizeof(s3gaze_frame) * s->n);
  }
  if (k) {
    s->ring_head = (s->ring_head + k) % s->ring_frames;
    s->ring_count -= k;
  }
  *frames_out = k;
  // Room was made: audio waiting for it can go through now.
  if (k && s->streaming_ok && !s->finished) return s->drain();
  return S3GAZE_OK;
}

S3GAZE_API size_t s3gaze_frames_ready(const s3gaze_session* s) { return s ? s->ring_count : 0; }

S3GAZE_API int s3gaze_stream_finish(s3gaze_session* s) {
  if (!s) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_stream_finish: session is NULL");
  return s->finish();
}

S3GAZE_API int s3gaze_stream_get_stats(const s3gaze_session* s, s3gaze_stream_stats* out) {
  if (!s || !out) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_stream_get_stats: NULL argument");
  std::memset(out, 0, sizeof *out);
  for (std::size_t a = 0; a < s->tracks; ++a) {
    out->samples_in[a] = s->q[a].in;
    out->silence_filled[a] = s->q[a].filled;
    out->samples_dropped[a] = s->q[a].dropped;
  }
  out->samples_processed = s->processed;
  out->frames_emitted = s->emitted;
  return S3GAZE_OK;
}

S3GAZE_API int s3gaze_export(const s3gaze_session* s, const s3gaze_frame* frames, size_t frame_count, const char* path,
                             const char* format) {
  if (!s || !path || (!frames && frame_count > 0)) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_export: NULL argument");
  S3GAZE_GUARD_BEGIN
  io::format f = io::format::automatic;
  if (format && *format) {
    auto pf = io::parse_format(format);
    if (!pf) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_export: %s", pf.err().message().c_str());
    f = *pf;
  }
  std::vector<agent_frame> fr(frame_count * s->n);
  for (std::size_t i = 0; i < fr.size(); ++i) fr[i] = from_c(frames[i]);
  for (const agent_frame& x : fr)
    if (x.target < -1 || x.target >= static_cast<int>(s->targets.size()))
      return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_export: %s: a frame's target %d is out of range", path, x.target);
  const auto anim = io::make_animation(s->job, s->fps, fr, path);
  auto r = io::write_animation(anim, path, f);
  if (!r) {
    const io::error& e = r.err();
    const bool io_fail = e.problem.rfind("cannot create", 0) == 0 || e.problem.rfind("write failed", 0) == 0 ||
                         e.problem.rfind("cannot rename", 0) == 0;
    return fail(io_fail ? S3GAZE_ERR_IO : S3GAZE_ERR_BAD_INPUT, "%s", e.message().c_str());
  }
  return S3GAZE_OK;
  S3GAZE_GUARD_END
}

S3GAZE_API int s3gaze_read_wav(const char* path, float** samples, size_t* n, int32_t* rate) {
  if (!path || !samples || !n || !rate) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_read_wav: NULL argument");
  *samples = nullptr;
  *n = 0;
  *rate = 0;
  S3GAZE_GUARD_BEGIN
  auto w = io::read_wav(path);
  if (!w) return fail_io(w.err());
  float* p = static_cast<float*>(std::malloc(sizeof(float) * (w->samples.size() ? w->samples.size() : 1)));
  if (!p) return fail(S3GAZE_ERR_NO_MEMORY, "s3gaze_read_wav: out of memory");
  std::memcpy(p, w->samples.data(), sizeof(float) * w->samples.size());
  *samples = p;
  *n = w->samples.size();
  *rate = w->sample_rate;
  return S3GAZE_OK;
  S3GAZE_GUARD_END
}

S3GAZE_API void s3gaze_free(void* p) { std::free(p); }

S3GAZE_API int s3gaze_features(const float* x, size_t n, int32_t rate, s3gaze_feature_frame* out, size_t cap, size_t* frames_out) {
  if (!frames_out || (!x && n > 0)) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_features: NULL argument");
  *frames_out = 0;
  if (!rate_ok(rate)) return fail(S3GAZE_ERR_INVALID_ARGUMENT, "s3gaze_features: sample_rate %d is not in [%d, %d]", rate, k_min_rate, k_max_rate);
  S3GAZE_GUARD_BEGIN
  std::vector<float> v(x, x + n);
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return fail(S3GAZE_ERR_NON_FINITE, "s3gaze_features: sample %zu is not finite", i);
  v = resample_whole(std::move(v), rate);
  using fx_t = s3gaze::audio::feature_extractor<s3gaze::audio::default_features>;
  const std::size_t frames = fx_t::frame_count(v.size());
  if (!out) {
    *frames_out = frames;
    return S3GAZE_OK;
  }
  auto fx = std::make_unique<fx_t>();
  std::vector<s3gaze::audio::feature_frame> fr(frames);
  fr.resize(fx->run(s3gaze::span<const float>(v), s3gaze::span<s3gaze::audio::feature_frame>(fr)));
  if (cap < fr.size()) return fail(S3GAZE_ERR_CAPACITY, "s3gaze_features: out holds %zu frames, %zu needed", cap, fr.size());
  for (std::size_t k = 0; k < fr.size(); ++k) {
    s3gaze_feature_frame& o = out[k];
    const auto& f = fr[k];
    std::memcpy(o.mfcc, f.mfcc, sizeof o.mfcc);
    std::memcpy(o.logfbank, f.logfbank, sizeof o.logfbank);
    std::memcpy(o.ssc, f.ssc, sizeof o.ssc);
    std::memcpy(o.mel, f.mel, sizeof o.mel);
    o.energy_db = f.energy_db;
    o.f0_hz = f.f0_hz;
    o.voiced = f.voiced ? 1.f : 0.f;
    o.speech = f.speech ? 1.f : 0.f;
    o.periodicity = f.periodicity;
  }
  *frames_out = fr.size();
  return S3GAZE_OK;
  S3GAZE_GUARD_END
}

}  // extern "C"
