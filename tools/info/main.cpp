// tactile info FILE.mcap...: what a recording holds, like `ros2 bag info`: duration, start and end, and per
// topic the type, message count, rate and size; the chunks' compression.
#include "tactile/cli/main.hpp"

#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>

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

}  // namespace

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile info", [&] {
    CLI::App app{
        "Show what MCAP recordings hold, like `ros2 bag info`: duration, start, end, messages,\n"
        "compression and, per topic, type, count, rate and payload size.\n"
        "A file cut short by a crash has no summary: repair it with `tactile mcap recover`."};
    std::vector<std::string> files;
    bool fast = false;
    app.add_option("files", files, "MCAP files")->required()->check(CLI::ExistingFile);
    app.add_flag("--summary-only", fast, "read only the summary (no per-topic sizes; fast on huge files)");
    tactile::cli::parse(app, argc, argv);
    for (size_t i = 0; i < files.size(); ++i) {
      if (i) std::printf("\n");
      info(files[i], !fast);
    }
    return 0;
  });
}
