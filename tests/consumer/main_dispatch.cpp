// SPDX-License-Identifier: MIT
// A portable (no -m flags) program linked to s3gaze::dispatch: the pipeline runs on the widest
// kernel table this CPU has. Prints the table and checks the frames are there and finite.
#include <s3gaze/net/simd/dispatch.hpp>
#include <s3gaze/pipeline/pipeline.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#if !defined(S3GAZE_DISPATCH) || !S3GAZE_DISPATCH
#error "s3gaze::dispatch must define S3GAZE_DISPATCH=1 for its users"
#endif

int main() {
  using pipe_t = s3gaze::pipeline::pipeline<>;
  pipe_t::scene_type sc;
  for (int s = 0; s < 2; ++s) {  // two agents 1.2 m apart, face to face
    s3gaze::gaze::agent a;
    a.name = s ? "b" : "a";
    a.position = s3gaze::vec3(s ? 0.6f : -0.6f, 1.6f, 0.f);
    a.facing = s3gaze::vec3(s ? -1.f : 1.f, 0.f, 0.f);
    sc.agents.push_back(a);
  }
  std::vector<float> tr[2];
  for (int s = 0; s < 2; ++s) {
    tr[s].resize(16000 * 4);
    for (std::size_t i = 0; i < tr[s].size(); ++i) {
      const double t = static_cast<double>(i) / 16000.0;
      const bool on = (static_cast<int>(t / 1.3) % 2) == s;
      tr[s][i] = on ? static_cast<float>(0.3 * std::sin(2 * 3.14159265 * (s ? 120 : 190) * t)) : 0.f;
    }
  }
  s3gaze::pipeline::run_inputs in;
  in.fps = 30;
  auto p = std::make_unique<pipe_t>();
  if (p->init(sc, in) != s3gaze::status::ok) return 1;
  std::vector<s3gaze::pipeline::agent_frame> out(p->frame_count(tr[0].size()) * 2);
  s3gaze::span<const float> spans[2] = {{tr[0].data(), tr[0].size()}, {tr[1].data(), tr[1].size()}};
  const auto r = p->run(s3gaze::span<const s3gaze::span<const float>>(spans, 2), out);
  if (r.st != s3gaze::status::ok || r.frames != p->frame_count(tr[0].size())) return 1;
  for (const auto& f : out)
    if (!std::isfinite(f.head[1]) || !std::isfinite(f.eye_left[1])) return 1;
  const auto isa = s3gaze::dispatch::active_isa();
  std::printf("s3gaze::dispatch: %zu frames on the %s table (best on this CPU: %s)\n", r.frames,
              s3gaze::dispatch::isa_name(isa), s3gaze::dispatch::isa_name(s3gaze::dispatch::best_isa()));
  return s3gaze::dispatch::isa_supported(isa) ? 0 : 1;  // S3GAZE_ISA may force a narrower table
}
