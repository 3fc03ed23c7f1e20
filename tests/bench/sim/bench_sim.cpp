// Renderer throughput on one core: frames per second of Simulator::step over scripted episodes of all
// 7 classes (objects of the training set), per image size, encoding and render preset. Run by hand:
//   build/bin/bench_sim [--benchmark_filter=...]
// The goal: >= 500 frames/s at 320x240 and >= 150 frames/s at 640x480.
#include <benchmark/benchmark.h>

#include <vector>

#include "tactile/sim/episode.hpp"

namespace {

using namespace tactile::sim;

struct Scripts {
  std::vector<Script> all;
  explicit Scripts(int per_class) {
    const auto& objs = objects(ObjectSet::Training);
    for (int c = 0; c < tactile::kNumEventClasses; ++c) {
      for (int k = 0; k < per_class; ++k) {
        all.push_back(make_script(static_cast<tactile::EventClass>(c), objs[(c * 5 + k * 3) % objs.size()],
                                  EpisodeOptions{}, 1000 + c * 10 + k));
      }
    }
  }
};

const Scripts& scripts() {
  static const Scripts s(3);
  return s;
}

void run(benchmark::State& state, SimConfig cfg) {
  Simulator sim(cfg);
  const auto& sc = scripts().all;
  // Warm the scene pool (background textures are made once per simulator and reused by every episode).
  for (uint64_t seed = 0; seed < 8; ++seed) sim.reset(seed);
  size_t e = 0, i = 0;
  sim.reset(0);
  sim.set_object(sc[0].object);
  int64_t frames = 0;
  for (auto _ : state) {
    Frame f = sim.step(sc[e].states[i], 1.0 / 30.0, sc[e].cues[i]);
    benchmark::DoNotOptimize(f.image.data);
    ++frames;
    if (++i == sc[e].states.size()) {
      i = 0;
      e = (e + 1) % sc.size();
      state.PauseTiming();
      sim.reset(e);
      sim.set_object(sc[e].object);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(frames);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

SimConfig config(SensorModel s, RenderOptions r, Encoding enc = Encoding::Bgr8, bool images = true) {
  SimConfig c;
  c.sensor = s;
  c.render = r;
  c.render.encoding = enc;
  c.render_images = images;
  return c;
}

void BM_Render320_Bgr(benchmark::State& s) { run(s, config(SensorModel::fv320(), RenderOptions::typical())); }
void BM_Render320_Mono(benchmark::State& s) {
  run(s, config(SensorModel::fv320(), RenderOptions::typical(), Encoding::Mono8));
}
void BM_Render320_Worst(benchmark::State& s) { run(s, config(SensorModel::fv320(), RenderOptions::worst())); }
void BM_Render640_Bgr(benchmark::State& s) { run(s, config(SensorModel::fv640(), RenderOptions::typical())); }
void BM_Render640_Mono(benchmark::State& s) {
  run(s, config(SensorModel::fv640(), RenderOptions::typical(), Encoding::Mono8));
}
void BM_Render640_Worst(benchmark::State& s) { run(s, config(SensorModel::fv640(), RenderOptions::worst())); }
void BM_GroundTruthOnly640(benchmark::State& s) {
  run(s, config(SensorModel::fv640(), RenderOptions::typical(), Encoding::Bgr8, false));
}

BENCHMARK(BM_Render320_Bgr)->MinTime(2.0);
BENCHMARK(BM_Render320_Mono)->MinTime(2.0);
BENCHMARK(BM_Render320_Worst)->MinTime(2.0);
BENCHMARK(BM_Render640_Bgr)->MinTime(2.0);
BENCHMARK(BM_Render640_Mono)->MinTime(2.0);
BENCHMARK(BM_Render640_Worst)->MinTime(2.0);
BENCHMARK(BM_GroundTruthOnly640)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
