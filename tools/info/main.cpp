// tactile info FILE...: what a recording holds, like `ros2 bag info`: duration, start and end, and per topic the
// type, message count, rate and size; the chunks' compression. A dataset file (.tds) instead: its metadata, windows
// per split and class, objects, frames, and the field magnitudes with the windows beyond what a gel allows.
#include "tactile/cli/main.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/dataset/dataset.hpp"
#include "tactile/mcap/reader.hpp"

namespace {

using namespace tactile::mcap;

std::string human_bytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) {
    b /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", b, units[u]);
  return buf;
}

std::string human_time(uint64_t ns) {
  std::time_t s = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char date[64];
  std::strftime(date, sizeof date, "%b %e %Y %H:%M:%S", &tm);
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s.%03u UTC (%" PRIu64 ".%09" PRIu64 ")", date,
                static_cast<unsigned>((ns / 1'000'000) % 1000), ns / 1'000'000'000, ns % 1'000'000'000);
  return buf;
}

void info(const std::string& path, bool scan) {
  Reader r(path);
  const Summary& s = r.summary();
  std::map<uint16_t, uint64_t> bytes;
  if (scan) {
    RecordVisitor v;
    v.on_message = [&](const Channel& c, const MessageView& m) { bytes[c.id] += m.size; };
    r.read_sequential(v);
  }
  uint64_t start = s.statistics ? s.statistics->message_start_time : 0;
  uint64_t end = s.statistics ? s.statistics->message_end_time : 0;
  double duration = end > start ? static_cast<double>(end - start) * 1e-9 : 0.0;
  std::printf("Files:             %s\n", path.c_str());
  std::printf("Bag size:          %s\n", human_bytes(static_cast<double>(r.file_size())).c_str());
  std::printf("Storage id:        mcap (profile '%s', written by '%s')\n", r.header().profile.c_str(),
              r.header().library.c_str());
  std::printf("Duration:          %.3fs\n", duration);
  if (s.statistics && s.statistics->message_count > 0) {
    std::printf("Start:             %s\n", human_time(start).c_str());
    std::printf("End:               %s\n", human_time(end).c_str());
  }
  std::printf("Messages:          %" PRIu64 "\n", s.statistics ? s.statistics->message_count : 0);
  std::map<std::string, uint64_t> per_comp;
  uint64_t comp = 0, uncomp = 0;
  for (const auto& ci : s.chunk_indexes) {
    per_comp[ci.compression.empty() ? "none" : ci.compression]++;
    comp += ci.compressed_size;
    uncomp += ci.uncompressed_size;
  }
  std::string cs;
  for (const auto& [name, n] : per_comp) cs += (cs.empty() ? "" : ", ") + name + " " + std::to_string(n);
  std::printf("Chunks:            %zu (%s)\n", s.chunk_indexes.size(), cs.empty() ? "-" : cs.c_str());
  if (uncomp > 0) {
    std::printf("Compression:       %s -> %s (%.1f %%)\n", human_bytes(static_cast<double>(uncomp)).c_str(),
                human_bytes(static_cast<double>(comp)).c_str(),
                100.0 * static_cast<double>(comp) / static_cast<double>(uncomp));
  }
  std::printf("Topic information:");
  bool first = true;
  for (const auto& [id, c] : s.channels) {
    uint64_t n = 0;
    if (s.statistics) {
      auto it = s.statistics->channel_message_counts.find(id);
      if (it != s.statistics->channel_message_counts.end()) n = it->second;
    }
    auto sc = s.schemas.find(c.schema_id);
    std::string type = sc == s.schemas.end() ? "(no schema)" : sc->second.name;
    std::printf("%sTopic: %s | Type: %s | Count: %" PRIu64 " | Serialization Format: %s | Rate: %.2f Hz",
                first ? " " : "\n                   ", c.topic.c_str(), type.c_str(), n, c.message_encoding.c_str(),
                duration > 0 ? static_cast<double>(n) / duration : 0.0);
    if (scan) std::printf(" | Size: %s", human_bytes(static_cast<double>(bytes[id])).c_str());
    first = false;
  }
  std::printf("\n");
}

// A dataset: metadata, windows per split and class, objects, frames, and per window its largest displacement (the
// largest |d| over its cells and frames): percentiles, and the windows beyond suspect_px, which no gel reaches (a
// tracking failure in the pipeline that made them: `tactile sim describe -c CLASS SEED` replays a generated one).
void dataset_info(const std::string& path, double suspect_px, size_t list) {
  namespace ds = tactile::dataset;
  // One pass over the file, a chunk at a time: what is listed below is kept per window, the frames are not.
  const ds::Split splits[] = {ds::Split::Train, ds::Split::Validation, ds::Split::HeldOut};
  std::map<std::pair<int, int>, size_t> count;
  std::map<int, std::set<std::string>> objects;
  std::set<std::string> shapes;
  struct Peak {  // a window's largest displacement
    double px;
    ds::Split split;
    tactile::EventClass label;
    std::string object;
    uint64_t seed;
  };
  std::vector<Peak> peaks;
  size_t non_finite = 0;
  const ds::Metadata metadata = ds::for_each_sample(path, [&](ds::Sample& s) {
    ++count[{static_cast<int>(s.split), static_cast<int>(s.label)}];
    if (!s.object.empty()) objects[static_cast<int>(s.split)].insert(s.object);
    char shape[96];
    const int rows = s.frames.empty() ? 0 : s.frames.front().rows, cols = s.frames.empty() ? 0 : s.frames.front().cols;
    std::snprintf(shape, sizeof shape, "%zu frames of %dx%d at %.4g Hz", s.frames.size(), rows, cols,
                  static_cast<double>(s.rate_hz));
    shapes.insert(shape);
    double m = 0;
    bool finite = true;
    for (const auto& f : s.frames)
      for (size_t i = 0; i < f.dx.size() && i < f.dy.size(); ++i) {
        const double v = std::hypot(static_cast<double>(f.dx[i]), static_cast<double>(f.dy[i]));
        if (!std::isfinite(v)) finite = false;
        else m = std::max(m, v);
      }
    non_finite += !finite;
    peaks.push_back({m, s.split, s.label, std::move(s.object), s.seed});
  });
  std::printf("File:              %s\n", path.c_str());
  std::printf("Size:              %s\n", human_bytes(static_cast<double>(std::filesystem::file_size(path))).c_str());
  std::printf("Format:            tactile dataset (docs/dataset-format.md), %zu windows\n", peaks.size());
  std::printf("Metadata:");
  bool first = true;
  for (const auto& [k, v] : metadata) {
    if (k == "training_objects" || k == "held_out_objects") continue;  // listed below
    std::printf("%s%s: %s\n", first ? "          " : "                   ", k.c_str(), v.c_str());
    first = false;
  }
  if (first) std::printf("          -\n");
  std::printf("Windows:           %-18s", "class");
  for (auto sp : splits) std::printf(" %10s", std::string(ds::split_name(sp)).c_str());
  std::printf("\n");
  for (int c = 0; c < tactile::kNumEventClasses; ++c) {
    std::printf("                   %-18s", std::string(tactile::kEventNames[static_cast<size_t>(c)]).c_str());
    for (auto sp : splits) std::printf(" %10zu", count[{static_cast<int>(sp), c}]);
    std::printf("\n");
  }
  std::printf("Objects:");
  first = true;
  for (auto sp : splits) {
    const auto& o = objects[static_cast<int>(sp)];
    std::string names;
    for (const auto& n : o) names += (names.empty() ? "" : ", ") + n;
    std::printf("%s%-10s %zu: %s\n", first ? "           " : "                   ",
                std::string(ds::split_name(sp)).c_str(), o.size(), names.empty() ? "-" : names.c_str());
    first = false;
  }
  std::printf("Frames:");
  first = true;
  for (const auto& sh : shapes) {
    std::printf("%s%s\n", first ? "            " : "                   ", sh.c_str());
    first = false;
  }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.px > b.px; });
  const auto pct = [&](double q) {
    return peaks.empty() ? 0.0 : peaks[static_cast<size_t>((1.0 - q) * static_cast<double>(peaks.size() - 1))].px;
  };
  std::printf("Largest |d|:       per window (px): median %.2f, p90 %.2f, p99 %.2f, max %.2f\n", pct(0.5), pct(0.9),
              pct(0.99), peaks.empty() ? 0.0 : peaks.front().px);
  size_t beyond = 0;
  for (const auto& p : peaks) beyond += p.px > suspect_px;
  char label[48];
  std::snprintf(label, sizeof label, "Beyond %.0f px:", suspect_px);
  std::printf("%-19s%zu window%s%s\n", label, beyond, beyond == 1 ? "" : "s",
              beyond ? " (more than a gel's markers move: a tracking failure in the pipeline that made them)" : "");
  for (size_t i = 0; i < beyond && i < list; ++i) {
    const auto& p = peaks[i];
    std::printf("                   %8.1f px  %-10s %-18s %-16s seed %" PRIu64 "\n", p.px,
                std::string(ds::split_name(p.split)).c_str(), std::string(tactile::event_name(p.label)).c_str(),
                p.object.c_str(), p.seed);
  }
  if (beyond > list) std::printf("                   ... and %zu more\n", beyond - list);
  if (non_finite) std::printf("Non-finite:        %zu windows hold NaN or infinite values\n", non_finite);
}

}  // namespace

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile info", [&] {
    CLI::App app{
        "Show what MCAP recordings hold, like `ros2 bag info`: duration, start, end, messages,\n"
        "compression and, per topic, type, count, rate and payload size.\n"
        "A file cut short by a crash has no summary: repair it with `tactile mcap recover`.\n"
        "A dataset file (tactile dataset, .tds): metadata, windows per split and class, objects, frames,\n"
        "and the field magnitudes, with the windows beyond what a gel allows (--suspect-px)."};
    std::vector<std::string> files;
    bool fast = false;
    double suspect_px = 60;
    size_t list = 10;
    app.add_option("files", files, "MCAP recordings or dataset files")->required()->check(CLI::ExistingFile);
    app.add_flag("--summary-only", fast, "MCAP: read only the summary (no per-topic sizes; fast on huge files)");
    app.add_option("--suspect-px", suspect_px,
                   "datasets: list windows with a displacement beyond this (px; a 640x480 FingerVision's gel moves "
                   "its markers about 45 px at most; halve it at 320x240)")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    app.add_option("--list", list, "datasets: how many of those windows to list")->capture_default_str();
    tactile::cli::parse(app, argc, argv);
    for (size_t i = 0; i < files.size(); ++i) {
      if (i) std::printf("\n");
      if (tactile::dataset::is_dataset_file(files[i])) dataset_info(files[i], suspect_px, list);
      else info(files[i], !fast);
    }
    return 0;
  });
}
