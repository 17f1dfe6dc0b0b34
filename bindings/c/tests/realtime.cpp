// SPDX-License-Identifier: MIT
// capi_realtime_test SCENE: the C API's streaming calls allocate nothing and make no system
// call once the session exists.
//  - allocation: malloc/calloc/realloc/aligned_alloc/posix_memalign/memalign/free of this
//    process are interposed here and counted (the shared library's operator new ends in them);
//  - system calls: a forked child enters seccomp strict mode (only read, write, _exit and
//    sigreturn allowed; any other system call kills it with SIGKILL) around the streaming loop.
// Both run the scene's two WAVs pushed per agent in 10 ms blocks (one as int16, at 16 kHz,
// and a 48 kHz float copy through the resampler), with pulls, a word, a tag, a refused call
// (its error message is formatted on the hot path) and finish. The 16 kHz session scans the
// partner's face (the default), the 48 kHz one has s3gaze_options.face_scan = 0.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <linux/seccomp.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include "s3gaze.h"

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

static volatile long g_allocs = 0;
static volatile int g_counting = 0;

extern "C" {
void* malloc(size_t n) {
  if (g_counting) ++g_allocs;
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
  if (g_counting) ++g_allocs;
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
  if (g_counting) ++g_allocs;
  return __libc_realloc(p, n);
}
void* memalign(size_t al, size_t n) {
  if (g_counting) ++g_allocs;
  return __libc_memalign(al, n);
}
void* aligned_alloc(size_t al, size_t n) {
  if (g_counting) ++g_allocs;
  return __libc_memalign(al, n);
}
int posix_memalign(void** p, size_t al, size_t n) {
  if (g_counting) ++g_allocs;
  *p = __libc_memalign(al, n);
  return *p ? 0 : 12;
}
void free(void* p) {
  if (g_counting && p) ++g_allocs;
  __libc_free(p);
}
}

namespace {

void say(const char* s) { (void)!write(2, s, std::strlen(s)); }

struct streams {
  std::vector<float> a, b, b48;
  std::vector<int16_t> a16;
};

// The streaming loop; returns 0 if every call behaved. No allocation, no stdio inside.
int run(s3gaze_session* s, s3gaze_session* s48, const streams& x, s3gaze_frame* out, std::size_t cap, std::size_t* frames) {
  std::size_t got = 0, k = 0;
  const std::size_t n = x.a.size();
  for (std::size_t off = 0; off + 160 <= n; off += 160) {
    if (s3gaze_push_i16(s, 0, x.a16.data() + off, 160, 16000) != S3GAZE_OK) return 1;
    if (s3gaze_push_f32(s, 1, x.b.data() + off, 160, 16000) != S3GAZE_OK) return 2;
    if (s3gaze_push_f32(s48, 0, x.a.data() + off, 160, 16000) != S3GAZE_OK) return 3;
    if (s3gaze_push_f32(s48, 1, x.b48.data() + 3 * off, 480, 48000) != S3GAZE_OK) return 4;
    if (off == 16000 * 5) {
      if (s3gaze_push_word(s, 0, 40.0, 40.3, 1) != S3GAZE_OK) return 5;
      s3gaze_tag t;
      std::memset(&t, 0, sizeof t);
      t.kind = S3GAZE_TAG_NOD;
      t.agent = 1;
      t.target_hotspot = t.target_agent = -1;
      t.start_s = t.end_s = 7.0;
      if (s3gaze_push_tag(s, &t) != S3GAZE_OK) return 6;
      if (s3gaze_push_f32(s, 7, x.b.data(), 160, 16000) != S3GAZE_ERR_INVALID_ARGUMENT) return 7;  // error path
      if (s3gaze_last_error()[0] == '\0') return 8;
    }
    if (s3gaze_pull(s, out + 2 * got, cap - got, &k) != S3GAZE_OK) return 9;
    got += k;
    std::size_t k2 = 0;
    s3gaze_frame tmp[16];
    while (s3gaze_pull(s48, tmp, 8, &k2) == S3GAZE_OK && k2 > 0) {
    }
  }
  if (s3gaze_stream_finish(s) != S3GAZE_OK || s3gaze_stream_finish(s48) != S3GAZE_OK) return 10;
  do {
    if (s3gaze_pull(s, out + 2 * got, cap - got, &k) != S3GAZE_OK) return 11;
    got += k;
  } while (k > 0);
  *frames = got;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: capi_realtime_test SCENE\n");
    return 2;
  }
  streams x;
  {
    std::string dir(argv[1]);
    dir = dir.substr(0, dir.find_last_of('/'));
    for (int i = 0; i < 2; ++i) {
      float* p = nullptr;
      std::size_t n = 0;
      int32_t rate = 0;
      if (s3gaze_read_wav((dir + (i ? "/bob.wav" : "/alice.wav")).c_str(), &p, &n, &rate) != S3GAZE_OK) {
        std::fprintf(stderr, "%s\n", s3gaze_last_error());
        return 1;
      }
      (i ? x.b : x.a).assign(p, p + n);
      s3gaze_free(p);
    }
    x.a.resize(16000 * 12);  // 12 s is plenty
    x.b.resize(16000 * 12);
    for (float v : x.a) x.a16.push_back(static_cast<int16_t>(std::lrint(v * 32768.0)));
    x.b48.resize(3 * x.b.size());
    for (std::size_t i = 0; i < x.b48.size(); ++i) x.b48[i] = x.b[i / 3];
  }
  s3gaze_options o;
  s3gaze_options_init(&o);
  o.seed = 5;
  s3gaze_session *s = nullptr, *s48 = nullptr;
  if (s3gaze_session_open(argv[1], &o, &s) != S3GAZE_OK) {
    std::fprintf(stderr, "%s\n", s3gaze_last_error());
    return 1;
  }
  o.sample_rate[1] = 48000;
  o.face_scan = 0;
  if (s3gaze_session_open(argv[1], &o, &s48) != S3GAZE_OK) return 1;
  std::vector<s3gaze_frame> out(2 * 400);
  std::size_t frames = 0;

  // 1. Allocation counting.
  g_allocs = 0;
  g_counting = 1;
  const int rc = run(s, s48, x, out.data(), 400, &frames);
  g_counting = 0;
  std::printf("allocation counting: run rc %d, %zu frames, %ld allocator calls during streaming\n", rc, frames, (long)g_allocs);
  if (rc != 0 || g_allocs != 0 || frames != 360) return 1;

  // The counter sees the library's allocations: s3gaze_stream_reset allocates (pipeline init).
  g_allocs = 0;
  g_counting = 1;
  const int rr = s3gaze_stream_reset(s) | s3gaze_stream_reset(s48);
  g_counting = 0;
  std::printf("control: s3gaze_stream_reset made %ld allocator calls\n", (long)g_allocs);
  if (rr != S3GAZE_OK || g_allocs == 0) return 1;

  // 2. System calls: the same loop in a child under seccomp strict mode.
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    if (prctl(PR_SET_SECCOMP, SECCOMP_MODE_STRICT) != 0) _exit(90);
    std::size_t f2 = 0;
    const int r = run(s, s48, x, out.data(), 400, &f2);
    if (r == 0 && f2 != 360) say("wrong frame count under seccomp\n");
    syscall(SYS_exit, r == 0 && f2 == 360 ? 0 : 10 + r);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    std::printf("seccomp strict: the child was killed by signal %d (a forbidden system call)\n", WTERMSIG(status));
    return 1;
  }
  std::printf("seccomp strict: child exit code %d (0 = the streaming loop made no system call but write)\n", WEXITSTATUS(status));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return 1;
  // Control: under the same mode a system call (getpid) kills the child.
  const pid_t ctl = fork();
  if (ctl == 0) {
    if (prctl(PR_SET_SECCOMP, SECCOMP_MODE_STRICT) != 0) _exit(90);
    syscall(SYS_getpid);
    syscall(SYS_exit, 0);
  }
  waitpid(ctl, &status, 0);
  std::printf("control: getpid under seccomp strict %s\n", WIFSIGNALED(status) ? "killed the child" : "did NOT kill the child");
  if (!WIFSIGNALED(status)) return 1;
  s3gaze_session_close(s);
  s3gaze_session_close(s48);

  // 3. Allocation counting with s3gaze_options.low_latency = 1 (pipeline<low_latency_config>).
  s3gaze_options ol;
  s3gaze_options_init(&ol);
  ol.seed = 5;
  ol.low_latency = 1;
  s3gaze_session *l = nullptr, *l48 = nullptr;
  if (s3gaze_session_open(argv[1], &ol, &l) != S3GAZE_OK) return 1;
  ol.sample_rate[1] = 48000;
  if (s3gaze_session_open(argv[1], &ol, &l48) != S3GAZE_OK) return 1;
  g_allocs = 0;
  g_counting = 1;
  const int rl = run(l, l48, x, out.data(), 400, &frames);
  g_counting = 0;
  std::printf("low latency, allocation counting: run rc %d, %zu frames, %ld allocator calls during streaming\n", rl, frames,
              (long)g_allocs);
  if (rl != 0 || g_allocs != 0 || frames != 360) return 1;
  s3gaze_session_close(l);
  s3gaze_session_close(l48);
  return 0;
}
