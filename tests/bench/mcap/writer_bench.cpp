// Google Benchmark of tactile::mcap's writer alone: 640x480 mono8 simulator frames written at full speed
// with each compression, in the background thread (default) and in the caller's thread. Bytes/s is the
// payload rate the writer sustains; compare with 74 MB/s for 8 cameras at 30 Hz.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "tactile/mcap/writer.hpp"
#include "tactile/sim/simulator.hpp"

using namespace tactile;

namespace {

const std::vector<std::vector<uint8_t>>& frames() {
  static const auto f = [] {
    sim::SimConfig cfg;
    cfg.render.encoding = sim::Encoding::Mono8;
    sim::Simulator s(cfg);
    s.reset(5);
    std::vector<std::vector<uint8_t>> v;
    for (int i = 0; i < 16; ++i) {
      cv::Mat m = s.step(sim::ContactState{}).image;
      v.emplace_back(m.data, m.data + m.total());
    }
    return v;
  }();
  return f;
}

void write_frames(benchmark::State& state, mcap::Compression c, int level, bool background) {
  const auto& f = frames();
  std::string path = (std::filesystem::temp_directory_path() / "tactile-writer-bench.mcap").string();
  uint64_t bytes = 0;
  for (auto _ : state) {
    mcap::WriterOptions o;
    o.compression = c;
    o.compression_level = level;
    o.background = background;
    mcap::Writer w(path, o);
    uint16_t ch = w.add_channel(0, "/cam", "cdr");
    for (int i = 0; i < 240; ++i) {  // one second of 8 cameras
      const auto& d = f[static_cast<size_t>(i) % f.size()];
      w.write(ch, static_cast<uint64_t>(i), 0, d.data(), d.size());
      bytes += d.size();
    }
    w.close();
    state.counters["ratio_%"] =
        100.0 * static_cast<double>(w.stats().compressed_bytes) / static_cast<double>(w.stats().uncompressed_bytes);
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
  std::filesystem::remove(path);
}

}  // namespace

BENCHMARK_CAPTURE(write_frames, zstd1_background, mcap::Compression::Zstd, 1, true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(write_frames, zstd3_background, mcap::Compression::Zstd, 3, true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(write_frames, zstd1_caller, mcap::Compression::Zstd, 1, false)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(write_frames, lz4_background, mcap::Compression::Lz4, 0, true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(write_frames, none_background, mcap::Compression::None, 0, true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
