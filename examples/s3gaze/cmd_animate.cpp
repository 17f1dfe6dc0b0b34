// SPDX-License-Identifier: MIT
// `s3gaze animate SCENE.json -o OUT [...]`: a dialogue in, animation files out.
#include <cstdio>
#include <string>

#include <s3gaze/io/animation.hpp>
#include <s3gaze/io/pipeline_inputs.hpp>

#include "animate_common.hpp"
#include "command.hpp"

static const char* k_usage =
    "usage: s3gaze animate SCENE.json -o OUT [--format FMT] [--fps N] [--seed N] [--stream BLOCK] [--pad] [--strict]\n"
    "                      [--no-face-scan] [--low-latency]\n"
    "\n"
    "Animates the heads and eyes of the agents of SCENE.json (schema: docs/scene-schema.md):\n"
    "one WAV per agent (agent 'audio', or one 'channel' of a shared file) or one mixed WAV plus\n"
    "an RTTM diarization (scene 'mix' and 'rttm', agent 'rttm_speaker'); optional Whisper JSON\n"
    "transcripts (agent 'transcript') and a tagged script (scene 'script'). Paths are relative\n"
    "to the scene file. FLAC, MP3, Ogg Vorbis and Opus are read too when built with\n"
    "libsndfile; audio is read from disk in blocks and frames are written as they come.\n"
    "\n"
    "options:\n"
    "  -o, --output OUT   output file (required); written atomically (temporary file, then rename)\n"
    "  --format FMT       json | csv | bvh | gltf | glb | livelink | arkit | anim | svg | viewer;\n"
    "                     default: from OUT's extension (.json .csv .bvh .gltf .glb\n"
    "                     .livelink.csv .arkit.csv .anim .svg .html). gltf also writes OUT's .bin;\n"
    "                     viewer (.html) writes the self-contained viewer page with the\n"
    "                     animation and its audio inside (audio up to 16 MiB in all; larger\n"
    "                     audio is linked by its path relative to the page: keep it beside it);\n"
    "                     livelink writes one file per agent (OUT_<name>.livelink.csv) when\n"
    "                     the scene has several agents\n"
    "  --fps N            output frame rate, (0, 1000]; default: the scene's 'fps', else 30\n"
    "  --seed N           random seed (unsigned integer, default 1); same seed, same output\n"
    "  --stream BLOCK     run the streaming path in blocks of BLOCK samples (16 kHz) instead\n"
    "                     of the offline run; the output is byte-identical\n"
    "  --pad              pad shorter agent tracks with silence (default: tracks of different\n"
    "                     lengths are an error)\n"
    "  --strict           warnings are errors (exit 2)\n"
    "  --no-face-scan     in eye contact the eyes hold the partner's eye midpoint (default: the\n"
    "                     fixations move about the partner's face; docs/models.md); --face-scan,\n"
    "                     the default, is accepted too\n"
    "  --low-latency      the live configuration (pipeline::low_latency_config): each frame\n"
    "                     trails its audio by 143 ms instead of 1.3 s, at a realism cost\n"
    "                     (docs/latency.md); the output differs from the default's\n"
    "  -q, --quiet        print nothing on success (warnings still go to stderr)\n"
    "\n"
    "warnings (stderr, exit 0) for valid but probably wrong input: fewer than half of an\n"
    "agent's script words match its transcript; an RTTM that is empty, not an RTTM, or names\n"
    "no segment of an agent; two agents closer than 0.2 m.\n"
    "\n"
    "exit codes: 0 ok, 1 internal failure, 2 bad input or usage (the message names the file,\n"
    "the place in it and the problem)";

static int run_animate(s3gaze::cli::args& a) {
  using namespace s3gaze;
  std::string err;
  if (!a.parse({"-o", "--output", "--format", "--fps", "--seed", "--stream"}, {"--pad", "--strict", "--face-scan", "--no-face-scan", "--low-latency", "-q", "--quiet"}, err))
    return cli::bad_input(err + " (see s3gaze help animate)");
  if (a.positional().size() != 1) return cli::bad_input("animate needs exactly one SCENE.json (see s3gaze help animate)");
  cli::animate_request req;
  req.scene = a.positional()[0];
  req.output = a.has("-o") ? a.get("-o") : a.get("--output");
  if (req.output.empty()) return cli::bad_input("animate needs -o OUT (see s3gaze help animate)");
  if (!cli::parse_animate_options(a, req, err)) return cli::bad_input(err);
  const cli::animate_outcome out = cli::animate_one(req);
  for (const auto& w : out.warnings) std::fprintf(stderr, "s3gaze: warning: %s\n", w.c_str());
  for (const auto& n : out.notes) std::fprintf(stderr, "s3gaze: note: %s\n", n.c_str());
  if (out.code != cli::k_exit_ok) {
    std::fprintf(stderr, "s3gaze: error: %s\n", out.message.c_str());
    return out.code;
  }
  if (!a.has("-q") && !a.has("--quiet"))
    for (const auto& p : out.written) std::printf("wrote %s\n", p.c_str());
  return cli::k_exit_ok;
}

S3GAZE_REGISTER_COMMAND(animate, "animate a dialogue scene into animation files", k_usage, run_animate);
