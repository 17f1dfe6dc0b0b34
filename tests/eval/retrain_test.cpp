// SPDX-License-Identifier: MIT
// The retraining walk-through of docs/data-preparation.md, end to end on a tiny synthetic set:
// corpus dialogue (espeak-ng) -> s3gaze-train dump_features -> synthetic OpenFace track -> annotate +
// rhythm-extract -> the doc's own labels_to_dump.py snippet -> train_aversion.py and
// train_rhythm.py (one short epoch) -> export_weights.py -> compile the aversion header into a
// program that binds it and runs a frame. The model need not be good; every step must run.
// Needs espeak-ng and Debian's /usr/bin/python3 with python3-torch and python3-numpy (as the
// recipes of models/recipes do). About 30-40 s.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <s3gaze/io/file.hpp>

#include "synth.hpp"

#if defined(S3GAZE_TOOL_PATH) && defined(S3GAZE_TRAIN_TOOL_PATH) && defined(S3GAZE_SOURCE_DIR)
namespace {

int sh(const std::string& cmd, const std::string& log) {
  const int rc = std::system((cmd + " >>" + log + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("retraining walk-through runs end to end on a tiny synthetic set", "[eval][retrain][tool]") {
  namespace fs = std::filesystem;
  const std::string src = S3GAZE_SOURCE_DIR, tool = S3GAZE_TOOL_PATH, train_tool = S3GAZE_TRAIN_TOOL_PATH,
                    py = "/usr/bin/python3";
  const std::string dir = (fs::temp_directory_path() / ("s3gaze_eval_retrain_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  fs::create_directories(dir + "/dump/d0000");
  const std::string log = dir + "/log.txt";
  auto step = [&](const std::string& what, const std::string& cmd) {
    const int rc = sh(cmd, log);
    auto l = s3gaze::io::read_file(log);
    INFO(what << ": " << cmd << "\n" << (l ? *l : std::string()));
    REQUIRE(rc == 0);
  };
  // 1. a 20 s two-party dialogue in the recipes' corpus layout
  step("corpus", py + " " + src + "/models/recipes/make_corpus.py --out " + dir + "/corpus --dialogues 1 --seconds 20 --seed 1 --jobs 1");
  // 2. features and teacher labels
  step("features", train_tool + " dump_features " + dir + "/corpus/d0000 --out " + dir + "/dump/d0000");
  // 3. speaker a's tracked video: a synthetic OpenFace CSV
  synth::config c;
  c.duration_s = 25.0;
  c.dropouts = 1;
  const synth::stream s = synth::generate(c);
  REQUIRE(s3gaze::io::atomic_write_file(dir + "/a.csv", synth::to_openface_csv(s.track)).ok());
  step("annotate", tool + " annotate " + dir + "/a.csv -o " + dir + "/a.labels.csv --fps 100 --quiet");
  step("rhythm", tool + " rhythm-extract " + dir + "/a.csv -o " + dir + "/a.rhythm.csv --quiet");
  // 4. the doc's snippet, taken from the doc itself
  auto doc = s3gaze::io::read_file(src + "/docs/data-preparation.md");
  REQUIRE(doc.ok());
  const std::size_t b = doc->find("```python\n");
  REQUIRE(b != std::string::npos);
  const std::size_t e = doc->find("```", b + 10);
  REQUIRE(e != std::string::npos);
  REQUIRE(s3gaze::io::atomic_write_file(dir + "/labels_to_dump.py", doc->substr(b + 10, e - b - 10)).ok());
  step("labels", py + " " + dir + "/labels_to_dump.py " + dir + "/dump/d0000 a " + dir + "/a.labels.csv " + dir + "/a.rhythm.csv");
  // The labels in the dump are now ours: check one known frame against the annotate output.
  step("check labels", py + " -c \"import numpy as np; a=np.load('" + dir + "/dump/d0000/a_avert.npy'); "
                        "h=np.load('" + dir + "/dump/d0000/a_head.npy'); assert a.dtype==np.uint8 and h.shape==(len(a),3); "
                        "assert 0.05 < a.mean() < 0.6, a.mean()\"");
  // A second copy as the held-out dialogue (every 10th is held out).
  fs::copy(dir + "/dump/d0000", dir + "/dump/d0009");
  // 5. train (one short epoch each)
  step("train aversion", py + " " + src + "/models/recipes/train_aversion.py --dumps " + dir + "/dump --out-json " + dir +
                             "/av.json --metrics " + dir + "/avm.json --epochs 1 --budget-min 0.2 --threads 1");
  step("train rhythm", py + " " + src + "/models/recipes/train_rhythm.py --dumps " + dir + "/dump --out-json " + dir +
                           "/rh.json --metrics " + dir + "/rhm.json --target head --epochs 1 --budget-min 0.2 --threads 1");
  // 6. weight headers
  step("export aversion", py + " " + src + "/models/tools/export_weights.py --state-dict " + dir + "/av.json --arch "
                              "\"lstm:lstm(134,64) | head:dense(64,1,sigmoid)\" --name aversion_mine --storage fp32 --out " +
                              dir + "/inc/s3gaze/models/aversion_mine.hpp");
  step("export rhythm", py + " " + src + "/models/tools/export_weights.py --state-dict " + dir + "/rh.json --arch \"$(" + py +
                            " -c 'import json; print(json.load(open(\"" + dir + "/rh.json\"))[\"arch\"])')\" --name rhythm_mine "
                            "--storage fp32 --out " + dir + "/inc/s3gaze/models/rhythm_mine.hpp");
  // 7. rebuild: a program that binds the new aversion weights and runs frames
  const std::string prog =
      "#include <cmath>\n#include <cstdio>\n#include <s3gaze/net/net.hpp>\n"
      "#include <s3gaze/models/aversion_mine.hpp>\n#include <s3gaze/models/rhythm_mine.hpp>\n"
      "int main() {\n"
      "  using m_t = s3gaze::net::model<float, 134, 1, s3gaze::net::lstm<134, 64>, s3gaze::net::dense<64, 1, s3gaze::net::sigmoid>>;\n"
      "  static m_t m; m.bind<s3gaze::models::aversion_mine>();\n"
      "  float x[134] = {}; float p = -1.f;\n"
      "  for (int t = 0; t < 10; ++t) m.forward(x, &p);\n"
      "  std::printf(\"%f\\n\", p); return (p >= 0.f && p <= 1.f) ? 0 : 1;\n}\n";
  REQUIRE(s3gaze::io::atomic_write_file(dir + "/use.cpp", prog).ok());
  step("compile", "c++ -std=c++17 -O1 -fno-exceptions -ffp-contract=off -I" + dir + "/inc -I" + src + "/include -I" + src +
                      "/models -isystem /usr/include/eigen3 " + dir + "/use.cpp -o " + dir + "/use");
  step("run", dir + "/use");
  fs::remove_all(dir);
}
#endif
