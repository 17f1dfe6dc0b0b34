// SPDX-License-Identifier: MIT
// `s3gaze batch MANIFEST -j N`: many scenes on N threads; one bad scene never stops the rest.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <s3gaze/io/file.hpp>

#include "animate_common.hpp"
#include "command.hpp"

static const char* k_batch_usage =
    "usage: s3gaze batch MANIFEST [-j N] [--format FMT] [--fps N] [--seed N] [--stream BLOCK] [--pad] [--strict]\n"
    "                    [--no-face-scan] [-q]\n"
    "\n"
    "Animates every scene listed in MANIFEST: one job per line, 'SCENE.json OUTPUT' separated\n"
    "by whitespace (paths relative to the manifest's directory; wrap a path containing spaces\n"
    "in double quotes); blank lines and lines starting with '#' are skipped. Each output's\n"
    "format comes from its extension unless --format is given. Output folders that do not exist\n"
    "are created before the work starts (a folder that cannot be created fails its jobs at once).\n"
    "\n"
    "options:\n"
    "  -j, --jobs N       worker threads (default: the number of cores)\n"
    "  --format, --fps, --seed, --stream, --pad, --strict, --no-face-scan (--face-scan)\n"
    "                     as for s3gaze animate, for every job\n"
    "  -q, --quiet        no progress bar and no per-job lines\n"
    "\n"
    "Progress: when stdout is a terminal, a progress bar on stderr; otherwise (CI, cluster jobs,\n"
    "a pipe) one line per finished job on stdout: 'ok LINE SCENE -> OUTPUT (S s)' or\n"
    "'FAILED LINE SCENE -> OUTPUT: MESSAGE'. Warnings of a job go to stderr. Failures do not\n"
    "stop the other jobs; at the end a summary lists every failed job with its message.\n"
    "Exit code: 0 when every job succeeds, 1 when any job failed, 2 when the manifest (or the\n"
    "command line) is bad and nothing ran.\n"
    "\n"
    "Large manifests split across machines, e.g. with GNU parallel or a cluster array job:\n"
    "  split -n l/8 -d big.txt part_          # 8 parts: part_00 .. part_07\n"
    "  parallel -S host1,host2 s3gaze batch {} -j 2 ::: part_*\n"
    "  # SLURM: s3gaze batch part_$(printf %02d $SLURM_ARRAY_TASK_ID)";

namespace {

struct job {
  std::string scene, output;
  int line;
};

bool split_line(const std::string& line, std::vector<std::string>& f, std::string& err) {
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    std::string tok;
    if (line[i] == '"') {
      const std::size_t e = line.find('"', i + 1);
      if (e == std::string::npos) {
        err = "unclosed double quote";
        return false;
      }
      tok = line.substr(i + 1, e - i - 1);
      i = e + 1;
    } else {
      std::size_t e = i;
      while (e < line.size() && line[e] != ' ' && line[e] != '\t' && line[e] != '\r') ++e;
      tok = line.substr(i, e - i);
      i = e;
    }
    f.push_back(tok);
  }
  return true;
}

}  // namespace

static int run_batch(s3gaze::cli::args& a) {
  using namespace s3gaze;
  std::string err;
  if (!a.parse({"-j", "--jobs", "--format", "--fps", "--seed", "--stream"}, {"--pad", "--strict", "--face-scan", "--no-face-scan", "-q", "--quiet"}, err))
    return cli::bad_input(err + " (see s3gaze help batch)");
  if (a.positional().size() != 1) return cli::bad_input("batch needs exactly one MANIFEST (see s3gaze help batch)");
  const std::string manifest = a.positional()[0];
  cli::animate_request base;
  if (!cli::parse_animate_options(a, base, err)) return cli::bad_input(err);
  unsigned threads = std::thread::hardware_concurrency();
  if (threads == 0) threads = 1;
  const std::string jv = a.has("-j") ? a.get("-j") : a.get("--jobs");
  if (!jv.empty()) {
    std::uint64_t j = 0;
    if (!cli::parse_u64(jv, j) || j == 0 || j > 1024) return cli::bad_input("-j: '" + jv + "' is not a thread count in [1, 1024]");
    threads = static_cast<unsigned>(j);
  }
  const bool quiet = a.has("-q") || a.has("--quiet");

  auto text = io::read_file(manifest);
  if (!text) return cli::bad_input(text.err().message());
  std::vector<job> jobs;
  {
    std::size_t pos = 0;
    int line_no = 0;
    while (pos < text->size()) {
      std::size_t nl = text->find('\n', pos);
      if (nl == std::string::npos) nl = text->size();
      const std::string line = text->substr(pos, nl - pos);
      pos = nl + 1;
      ++line_no;
      std::vector<std::string> f;
      if (!split_line(line, f, err)) return cli::bad_input(manifest + ": line " + std::to_string(line_no) + ": " + err);
      if (f.empty() || f[0][0] == '#') continue;
      if (f.size() != 2)
        return cli::bad_input(manifest + ": line " + std::to_string(line_no) + ": expected 'SCENE OUTPUT', found " +
                              std::to_string(f.size()) + " field(s)");
      jobs.push_back({io::resolve_relative(manifest, f[0]), io::resolve_relative(manifest, f[1]), line_no});
    }
  }
  if (jobs.empty()) return cli::bad_input(manifest + ": no jobs (a line per scene: 'SCENE.json OUTPUT')");
  if (threads > jobs.size()) threads = static_cast<unsigned>(jobs.size());

  std::vector<cli::animate_outcome> results(jobs.size());
  // Output folders: created before the work starts; a folder that cannot be made fails its
  // jobs now instead of after their run.
  std::vector<bool> skip(jobs.size(), false);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::filesystem::path parent = std::filesystem::path(jobs[i].output).parent_path();
    if (parent.empty()) continue;
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec || !std::filesystem::is_directory(parent)) {
      skip[i] = true;
      results[i].code = cli::k_exit_failure;
      results[i].message = parent.string() + ": cannot create the output folder" + (ec ? ": " + ec.message() : std::string());
    }
  }
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print_mutex;
  const bool tty = !quiet && ::isatty(::fileno(stdout)) && ::isatty(::fileno(stderr));
  const bool lines = !quiet && !::isatty(::fileno(stdout));  // CI, cluster jobs, pipes
  const auto t0 = std::chrono::steady_clock::now();
  auto draw = [&](std::size_t d) {
    const std::size_t n = jobs.size(), width = 30;
    const std::size_t fill = n ? d * width / n : width;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\r[%s%s] %zu/%zu  %.1f s", std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(),
                 d, n, el);
    std::fflush(stderr);
  };
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      cli::animate_request req = base;
      req.scene = jobs[i].scene;
      req.output = jobs[i].output;
      const auto j0 = std::chrono::steady_clock::now();
      if (!skip[i]) {
        try {
          results[i] = cli::animate_one(req);
        } catch (const std::exception& e) {  // e.g. out of memory: report, carry on
          results[i].code = cli::k_exit_failure;
          results[i].message = std::string("internal error: ") + e.what();
        }
      }
      const double js = std::chrono::duration<double>(std::chrono::steady_clock::now() - j0).count();
      const std::size_t d = done.fetch_add(1) + 1;
      std::lock_guard<std::mutex> lock(print_mutex);
      for (const auto& w : results[i].warnings)
        std::fprintf(stderr, "s3gaze: warning: %s: line %d: %s\n", manifest.c_str(), jobs[i].line, w.c_str());
      if (lines) {
        if (results[i].code == cli::k_exit_ok)
          std::printf("ok %d %s -> %s (%.2f s)\n", jobs[i].line, jobs[i].scene.c_str(), jobs[i].output.c_str(), js);
        else
          std::printf("FAILED %d %s -> %s: %s\n", jobs[i].line, jobs[i].scene.c_str(), jobs[i].output.c_str(),
                      results[i].message.c_str());
        std::fflush(stdout);
      }
      if (tty) draw(d);
    }
  };
  if (tty) draw(0);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (tty) std::fprintf(stderr, "\n");

  std::size_t failed = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i)
    if (results[i].code != cli::k_exit_ok) ++failed;
  // Any failed job: 1 (2 is kept for a bad manifest or command line, where nothing ran).
  const int code = failed ? cli::k_exit_failure : cli::k_exit_ok;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet || failed)
    std::fprintf(stderr, "s3gaze batch: %zu job(s), %zu ok, %zu failed, %.2f s on %u thread(s)\n", jobs.size(),
                 jobs.size() - failed, failed, el, threads);
  if (failed) {
    std::fprintf(stderr, "failed jobs:\n");
    for (std::size_t i = 0; i < jobs.size(); ++i)
      if (results[i].code != cli::k_exit_ok)
        std::fprintf(stderr, "  %s: line %d: %s\n", manifest.c_str(), jobs[i].line, results[i].message.c_str());
  }
  return code;
}

S3GAZE_REGISTER_COMMAND(batch, "animate many scenes from a manifest on N threads", k_batch_usage, run_batch);
