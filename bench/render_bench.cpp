// Render + JPEG encode of the full default scene (54 blocks, two arms with
// tools) on llvmpipe, shaded with the stream's settings (Blinn-Phong, 1-tap PCF
// shadow map, procedural wood, post-process AA), still and with an arm
// moving (the shadow map redrawn every frame; the frame drawn whole, and drawn
// again only where the arm reaches), the same scene again (the picture
// reused), and as the fixed-function
// anchor, in the same run. cpu_all_threads_ms is the CPU time of the whole
// process a frame (llvmpipe's and the AA's threads included): on this shared
// machine it is steadier than wall time. Targets (issue 5): median
// <= 8 ms at 640x480 and <= 16 ms at 1280x720 for the shaded path.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <array>
#include <cstdio>
#include <memory>
#include <vector>

#include "bench/machine.h"
#include "engine/imaging/jpeg.h"
#include "engine/render/default_scene.h"
#include "engine/render/renderer.h"

namespace {

using namespace jenga;

RenderScene scene_at(int w, int h) {
  const Camera cam = orbit_camera(OrbitView{}, w, h);
  return build_scene(default_scene_input(DefaultSceneOptions{}, cam));
}

// CPU time of the whole process (llvmpipe's threads included), ms: on a
// machine shared with other jobs this is steadier than wall time
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

Renderer& renderer() {
  static Renderer r;  // one context for the whole run, as the render thread has
  return r;
}

// two views a hair apart, taken in turn: the renderer draws every frame
// (an unchanged scene would return the last picture), the shadow map is
// reused (no caster moved)
std::array<RenderScene, 2> nudged_scenes(int w, int h) {
  OrbitView v;
  const RenderScene a = build_scene(default_scene_input(DefaultSceneOptions{}, orbit_camera(v, w, h)));
  v.azimuth += 1e-4;
  return {a, build_scene(default_scene_input(DefaultSceneOptions{}, orbit_camera(v, w, h)))};
}

void BM_Shaded(benchmark::State& state) {
  const auto scenes = nudged_scenes(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  JpegEncoder jpeg;
  size_t bytes = 0;
  size_t frame = 0;
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) {
    const FrameView f = renderer().render_frame(scenes[frame++ % 2]);
    bytes = jpeg.encode_pixels(f.rgba, f.width, f.height, 4, true).size();
  }
  state.counters["jpeg_KB"] = static_cast<double>(bytes) / 1024.0;
  state.counters["cpu_all_threads_ms"] = (process_cpu_ms() - cpu0) / static_cast<double>(state.iterations());
}

// the same with the first arm swinging: every frame has a new caster pose,
// so the shadow map is drawn again each time (a static scene reuses it).
// BM_ShadedMoving draws every frame and shadow map whole (partial_redraw
// off); BM_ShadedMovingPartial is the default, which draws again only what
// the arm and its shadow reach; BM_ShadedMovingOrbit the default with the
// camera turning too (whole frames, the shadow map's moved texels only)
// (orbit: the camera turns a hair each frame as well, so every frame is drawn
// whole: a user orbiting the view while the arms move)
void shaded_moving(benchmark::State& state, Renderer& r, bool orbit = false) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  OrbitView view;
  SceneInput in = default_scene_input(DefaultSceneOptions{}, orbit_camera(view, w, h));
  std::vector<RenderScene> scenes;
  for (int k = 0; k < 8; ++k) {
    in.arms[0].q[0] += 0.02;
    if (orbit) {
      view.azimuth += 1e-4;
      in.camera = orbit_camera(view, w, h);
    }
    scenes.push_back(build_scene(in));
  }
  JpegEncoder jpeg;
  size_t frame = 0;
  double redrawn = 0;
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) {
    const FrameView f = r.render_frame(scenes[frame++ % scenes.size()]);
    redrawn += r.last_timings().redrawn;
    benchmark::DoNotOptimize(jpeg.encode_pixels(f.rgba, f.width, f.height, 4, true).data());
  }
  state.counters["cpu_all_threads_ms"] = (process_cpu_ms() - cpu0) / static_cast<double>(state.iterations());
  state.counters["redrawn"] = redrawn / static_cast<double>(state.iterations());
}

void BM_ShadedMoving(benchmark::State& state) {
  static Renderer whole([] {
    RenderOptions o;
    o.partial_redraw = false;
    return o;
  }());
  shaded_moving(state, whole);
}

void BM_ShadedMovingPartial(benchmark::State& state) { shaded_moving(state, renderer()); }
void BM_ShadedMovingOrbit(benchmark::State& state) { shaded_moving(state, renderer(), true); }

// the same with the shadow's former two PCF taps: the one-tap default beside
// it in the same run
void BM_ShadedTwoTaps(benchmark::State& state) {
  static Renderer two_taps([] {
    RenderOptions o;
    o.pcf_taps = 2;
    return o;
  }());
  const auto scenes = nudged_scenes(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  JpegEncoder jpeg;
  size_t frame = 0;
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) {
    const FrameView f = two_taps.render_frame(scenes[frame++ % 2]);
    benchmark::DoNotOptimize(jpeg.encode_pixels(f.rgba, f.width, f.height, 4, true).data());
  }
  state.counters["cpu_all_threads_ms"] = (process_cpu_ms() - cpu0) / static_cast<double>(state.iterations());
}

void BM_ShadedRenderOnly(benchmark::State& state) {
  const auto scenes = nudged_scenes(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  size_t frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer().render_frame(scenes[frame++ % 2]).rgba);
}

// the same scene again: the renderer hands back the picture it has
void BM_ShadedUnchanged(benchmark::State& state) {
  const RenderScene scene = scene_at(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(renderer().render_frame(scene).rgba);
}

void BM_Baseline(benchmark::State& state) {
  const RenderScene scene = scene_at(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  JpegEncoder jpeg;
  size_t bytes = 0;
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) {
    const FrameView f = renderer().render_baseline_frame(scene);
    bytes = jpeg.encode_pixels(f.rgba, f.width, f.height, 4, true).size();
  }
  state.counters["jpeg_KB"] = static_cast<double>(bytes) / 1024.0;
  state.counters["cpu_all_threads_ms"] = (process_cpu_ms() - cpu0) / static_cast<double>(state.iterations());
}

void BM_IdPass(benchmark::State& state) {
  const RenderScene scene = scene_at(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(renderer().render_ids(scene).ids.data());
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Args({640, 480})->Args({1280, 720});
  b->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true)->MinTime(0.5);
  b->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
}

BENCHMARK(BM_Shaded)->Apply(sizes);
BENCHMARK(BM_ShadedMoving)->Apply(sizes);
BENCHMARK(BM_ShadedMovingPartial)->Apply(sizes);
BENCHMARK(BM_ShadedMovingOrbit)->Apply(sizes);
BENCHMARK(BM_ShadedTwoTaps)->Apply(sizes);
BENCHMARK(BM_ShadedRenderOnly)->Apply(sizes);
BENCHMARK(BM_ShadedUnchanged)->Apply(sizes);
BENCHMARK(BM_Baseline)->Apply(sizes);
BENCHMARK(BM_IdPass)->Apply(sizes);

}  // namespace

int main(int argc, char** argv) {
  std::printf("machine: %s\nrenderer: %s\n", jenga::bench::machine_description().c_str(),
              renderer().gl_renderer().c_str());
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
