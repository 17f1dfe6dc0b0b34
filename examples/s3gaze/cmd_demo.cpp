// SPDX-License-Identifier: MIT
// `s3gaze demo [-o DIR]`: runs the shipped two-speaker dialogue and writes every format.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <s3gaze/io/file.hpp>

#include "animate_common.hpp"

#include "command.hpp"

static const char* k_demo_usage =
    "usage: s3gaze demo [-o DIR] [--data DEMO_DIR] [--viewer VIEWER.html] [--seed N] [--fps N]\n"
    "\n"
    "Animates the shipped 30-second two-speaker dialogue (examples/data/demo: synthesised with\n"
    "espeak-ng, two agents 1.2 m apart, three hotspots, a tagged script) and writes into DIR\n"
    "(default ./s3gaze-demo): demo.json, demo.csv, demo.bvh, demo.gltf + demo.bin, demo.glb,\n"
    "demo_<agent>.livelink.csv, demo.arkit.csv, demo.anim, demo.svg, the agents' WAVs, and the\n"
    "viewer page viewer.html (open it in a browser; it plays demo.json with the audio).\n"
    "\n"
    "options:\n"
    "  -o, --output DIR   output directory (created if missing)\n"
    "  --data DEMO_DIR    where the demo dialogue is; default: $S3GAZE_DEMO_DIR, then the\n"
    "                     directory compiled in (S3GAZE_DEMO_DIR), then <exe>/../share/s3gaze/demo,\n"
    "                     then ./examples/data/demo\n"
    "  --viewer FILE      copy this viewer page instead of the built-in one (which has the\n"
    "                     animation embedded, so it opens from file:// as it is)\n"
    "  --seed N, --fps N  as for s3gaze animate";

namespace {
namespace fs = std::filesystem;

std::string exe_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}

std::string first_existing(const std::vector<std::string>& candidates, const char* must_contain) {
  for (const auto& c : candidates) {
    if (c.empty()) continue;
    std::error_code ec;
    const fs::path p = must_contain ? fs::path(c) / must_contain : fs::path(c);
    if (fs::is_regular_file(p, ec)) return c;
  }
  return {};
}
}  // namespace

static int run_demo(s3gaze::cli::args& a) {
  using namespace s3gaze;
  std::string err;
  if (!a.parse({"-o", "--output", "--data", "--viewer", "--seed", "--fps"}, {"-q", "--quiet"}, err))
    return cli::bad_input(err + " (see s3gaze help demo)");
  if (!a.positional().empty()) return cli::bad_input("demo takes no positional arguments (see s3gaze help demo)");
  cli::animate_request base;
  if (!cli::parse_animate_options(a, base, err)) return cli::bad_input(err);
  const bool quiet = a.has("-q") || a.has("--quiet");
  const std::string out_dir = a.has("-o") ? a.get("-o") : a.get("--output", "s3gaze-demo");
  const std::string exe = exe_dir();

  std::string data;
  if (a.has("--data")) {
    data = a.get("--data");
    if (first_existing({data}, "scene.json").empty())
      return cli::bad_input(data + ": not a demo directory (no scene.json)");
  } else {
    const char* env = std::getenv("S3GAZE_DEMO_DIR");
    data = first_existing({env ? env : "",
#ifdef S3GAZE_DEMO_DIR
                           S3GAZE_DEMO_DIR,
#endif
                           exe.empty() ? "" : exe + "/../share/s3gaze/demo", "examples/data/demo"},
                          "scene.json");
    if (data.empty())
      return cli::bad_input("cannot find the demo dialogue; pass --data DIR (the repository's examples/data/demo)");
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return cli::bad_input(out_dir + ": cannot create directory: " + ec.message());

  auto job = io::load_pipeline_job<cli::tool_pipeline>(data + "/scene.json", base.load);
  if (!job) return cli::bad_input(job.err().message());
  // Copy the audio beside the outputs so the viewer page and the JSON find it there.
  for (auto& p : job->track_paths) {
    const fs::path dst = fs::path(out_dir) / fs::path(p).filename();
    auto bytes = io::read_file(p);
    if (!bytes) return cli::bad_input(bytes.err().message());
    auto w = io::atomic_write_file(dst.string(), *bytes);
    if (!w) return cli::bad_input(w.err().message());
    p = dst.string();
  }
  const std::string json_path = (fs::path(out_dir) / "demo.json").string();
  auto anim = io::animate(*job, base.run, json_path);
  if (!anim) {
    std::fprintf(stderr, "s3gaze: error: %s\n", anim.err().message().c_str());
    return cli::k_exit_failure;
  }
  static const char* k_outputs[] = {"demo.json", "demo.csv",          "demo.bvh",  "demo.gltf", "demo.glb",
                                    "demo.livelink.csv", "demo.arkit.csv", "demo.anim", "demo.svg"};
  for (const char* name : k_outputs) {
    const std::string path = (fs::path(out_dir) / name).string();
    auto w = io::write_animation_files(*anim, path, io::format::automatic);
    if (!w) return cli::bad_input(w.err().message());
    if (!quiet)
      for (const auto& p : *w) std::printf("wrote %s\n", p.c_str());
  }

  // The viewer page: the bundled three.js page embedded into the tool at build time
  // (viewer/dist/viewer.html, cmake/viewer_page.cmake), with this animation and its audio
  // embedded so it opens from file:// with no server and no file picking. --viewer FILE
  // copies another page instead.
  const std::string dst = (fs::path(out_dir) / "viewer.html").string();
  if (a.has("--viewer")) {
    const std::string viewer = a.get("--viewer");
    auto bytes = io::read_file(viewer);
    if (!bytes) return cli::bad_input(bytes.err().message());
    auto w = io::atomic_write_file(dst, *bytes);
    if (!w) return cli::bad_input(w.err().message());
  } else {
    auto w = io::write_viewer_html(dst, s3gaze_viewer_page::page(), &*anim);
    if (!w) return cli::bad_input(w.err().message());
  }
  if (!quiet) std::printf("wrote %s  (open it in a browser: heads, gaze rays, timeline, audio)\n", dst.c_str());
  if (!quiet) std::printf("demo: %zu agents, %zu frames at %g fps from %s\n", anim->agents.size(), anim->frame_count, anim->fps,
                          data.c_str());
  return cli::k_exit_ok;
}

S3GAZE_REGISTER_COMMAND(demo, "run the shipped two-speaker demo and write every format", k_demo_usage, run_demo);
