// Frames per second of the simulated camera at 640x480 on the stairs scene, one core
// (LP_NUM_THREADS=1 is set before the context is made unless the caller set it).
// The baseline, measured in the same run, is the ideal noise model: one pass over the frame.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>

#include "wayfind/scenes/scene.h"
#include "wayfind/sim/camera.h"

namespace {

using namespace wayfind;

struct Fixture {
  Fixture() {
    renderer = std::make_unique<sim::Renderer>();
    renderer->Upload(scenes::LoadScene(scenes::ResolveScene("stairs_down")));
  }
  std::unique_ptr<sim::Renderer> renderer;
  const sensors::Intrinsics k = sensors::Intrinsics::KinectV1();
};

Fixture& F() {
  static Fixture f;
  return f;
}

Eigen::Isometry3d Pose(int64_t i) {
  // Walk toward the stair edge so each frame differs.
  return sim::CameraPoseFromBody({0.5 + 0.01 * (i % 200), 0, 1.3}, 0, 20 * M_PI / 180, 0);
}

void BM_Baseline_IdealNoisePass(benchmark::State& state) {
  auto& f = F();
  sim::RenderedView view;
  f.renderer->Render(Pose(0), f.k, {false, false, false}, view);
  sensors::DepthImage out;
  sim::CleanDepth in{&f.k, &view.depth_m, nullptr, nullptr};
  for (auto _ : state) {
    sim::ApplyIdeal(in, out);
    benchmark::DoNotOptimize(out.mm.data());
  }
}
BENCHMARK(BM_Baseline_IdealNoisePass)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderDepthAndLabels(benchmark::State& state) {
  auto& f = F();
  sim::RenderedView view;
  int64_t i = 0;
  for (auto _ : state) {
    f.renderer->Render(Pose(i++), f.k, {false, true, false}, view);
    benchmark::DoNotOptimize(view.depth_m.data());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderDepthAndLabels)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderDepthOnly(benchmark::State& state) {
  auto& f = F();
  std::vector<float> depth;
  const sensors::Intrinsics k = sim::ScaledIntrinsics(f.k, static_cast<int>(state.range(0)));
  int64_t i = 0;
  for (auto _ : state) {
    f.renderer->RenderDepth(Pose(i++), k, depth);
    benchmark::DoNotOptimize(depth.data());
  }
}
BENCHMARK(BM_RenderDepthOnly)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("scale")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RenderWithKinectV1Noise(benchmark::State& state) {
  auto& f = F();
  sim::CameraConfig cfg;
  cfg.color = state.range(0) != 0;
  sim::SimCamera cam(*f.renderer, cfg, 1);
  sensors::RgbdFrame frame;
  int64_t i = 0;
  for (auto _ : state) {
    cam.Capture(Pose(i), i, frame);
    ++i;
    benchmark::DoNotOptimize(frame.depth.mm.data());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderWithKinectV1Noise)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("color")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_KinectV1NoiseOnly(benchmark::State& state) {
  auto& f = F();
  sim::RenderedView view;
  f.renderer->Render(Pose(0), f.k, {false, false, true}, view);
  sim::CleanDepth in{&f.k, &view.depth_m, &view.normal_C};
  std::mt19937_64 rng(1);
  sensors::DepthImage out;
  for (auto _ : state) {
    sim::ApplyKinectV1(in, {}, rng, out);
    benchmark::DoNotOptimize(out.mm.data());
  }
}
BENCHMARK(BM_KinectV1NoiseOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  setenv("LP_NUM_THREADS", "1", 0);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
