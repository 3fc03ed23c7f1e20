// Forward time T_f of the shipped models (paper Table 1) with the Eigen inference the services use, one
// thread. Benchmarks every *.tnn in models/ (or in $TACTILE_MODELS_DIR), and side by side the convolutions' matrix
// product on both instruction sets (gemm/<M>x<K>x<N>/portable and /avx2+fma; PixelMotionNet's four shapes). Run by
// hand:
//   build/bin/nn_bench --benchmark_min_time=1
// TACTILE_SIMD=portable runs the models on the portable product (docs/inference.md).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "gemm.hpp"
#include "tactile/nn/nn.hpp"

namespace fs = std::filesystem;
using namespace tactile;

namespace {

std::vector<Field> window(int n) {
  std::mt19937 rng(1);
  std::normal_distribution<float> d(0.f, 0.5f);
  std::vector<Field> w;
  for (int t = 0; t < n; ++t) {
    Field f(kFieldRows, kFieldCols);
    for (auto& v : f.dx) v = d(rng);
    for (auto& v : f.dy) v = d(rng);
    w.push_back(std::move(f));
  }
  return w;
}

void register_gemm() {
  using namespace tactile::nn::detail;
  const int shapes[][3] = {{16, 54, 900}, {64, 288, 225}, {16, 288, 900}, {2, 144, 900}};  // enc, cell, dec1, dec2
  for (const auto& s : shapes)
    for (Isa isa : {Isa::Portable, Isa::Avx2}) {
      if (isa == Isa::Avx2 && best_isa() != Isa::Avx2) continue;
      const std::string name = "gemm/" + std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" +
                               std::to_string(s[2]) + "/" + isa_name(isa);
      benchmark::RegisterBenchmark(name.c_str(), [s, isa](benchmark::State& st) {
        const Mat w = Mat::Random(s[0], s[1]), x = Mat::Random(s[1], s[2]);
        const Vec b = Vec::Random(s[0]);
        Mat out;
        for (auto _ : st) {
          gemm_bias(w, x, b, out, isa);
          benchmark::DoNotOptimize(out.data());
        }
        st.counters["GFLOP/s"] = benchmark::Counter(2.0 * s[0] * s[1] * s[2], benchmark::Counter::kIsIterationInvariantRate,
                                                    benchmark::Counter::kIs1000);
      })->Unit(benchmark::kMicrosecond);
    }
}

void register_all() {
  register_gemm();
  fs::path dir = std::getenv("TACTILE_MODELS_DIR") != nullptr ? fs::path(std::getenv("TACTILE_MODELS_DIR"))
                                                               : fs::path(TACTILE_MODELS_DIR_DEFAULT);
  if (!fs::is_directory(dir)) return;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".tnn") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    const auto file = nn::read_model_file(p);
    const std::string name = p.stem().string();
    if (file.spec.is_classifier()) {
      std::shared_ptr<nn::Classifier> clf = nn::make_classifier(file);
      benchmark::RegisterBenchmark(("classify/" + name).c_str(), [clf](benchmark::State& st) {
        const auto w = window(clf->input_frames());
        for (auto _ : st) benchmark::DoNotOptimize(clf->probabilities(w));
      })->Unit(benchmark::kMillisecond);
    } else {
      std::shared_ptr<nn::Predictor> pred = nn::make_predictor(file);
      benchmark::RegisterBenchmark(("predict5/" + name).c_str(), [pred](benchmark::State& st) {
        const auto w = window(pred->input_frames());
        for (auto _ : st) benchmark::DoNotOptimize(pred->predict(w, 5));
      })->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
