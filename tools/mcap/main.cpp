// tactile mcap recover|doctor: repair and check MCAP files.
#include "tactile/cli/main.hpp"

#include <cinttypes>
#include <cstdio>

#include "tactile/mcap/recover.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("tactile mcap", [&] {
    CLI::App app{"Repair and check MCAP recordings."};
    app.require_subcommand(1);
    auto* rec = app.add_subcommand("recover",
                                   "rebuild a complete file (indexes, summary, CRCs) from a truncated or damaged one; "
                                   "keeps every message of every intact chunk");
    std::string in, out, compression;
    rec->add_option("input", in, "damaged MCAP file")->required()->check(CLI::ExistingFile);
    rec->add_option("-o,--output", out, "repaired file (default: INPUT with .recovered.mcap)");
    rec->add_option("--compression", compression, "zstd, lz4 or none (default: as the input)");
    auto* doc = app.add_subcommand("doctor", "check a file completely; exit 1 and list the problems if any");
    std::vector<std::string> files;
    doc->add_option("files", files, "MCAP files")->required()->check(CLI::ExistingFile);
    tactile::cli::parse(app, argc, argv);

    if (*rec) {
      if (out.empty()) {
        out = in;
        if (out.size() > 5 && out.substr(out.size() - 5) == ".mcap") out.resize(out.size() - 5);
        out += ".recovered.mcap";
      }
      tactile::mcap::RecoverOptions o;
      if (!compression.empty()) o.compression = tactile::mcap::compression_from_name(compression);
      auto r = tactile::mcap::recover(in, out, o);
      std::printf("%s -> %s\n", in.c_str(), out.c_str());
      std::printf("  read %" PRIu64 " of %" PRIu64 " bytes; stopped at: %s\n", r.valid_bytes, r.input_bytes,
                  r.stop_reason.c_str());
      std::printf("  kept %" PRIu64 " messages in %" PRIu64 " chunks, %" PRIu64 " schemas, %" PRIu64
                  " channels, %" PRIu64 " metadata\n",
                  r.messages, r.chunks_kept, r.schemas, r.channels, r.metadata);
      if (r.messages > 0) {
        std::printf("  log time %.3f .. %.3f s\n", static_cast<double>(r.first_log_time) * 1e-9,
                    static_cast<double>(r.last_log_time) * 1e-9);
      }
      if (r.chunks_dropped || r.messages_skipped) {
        std::printf("  dropped %" PRIu64 " damaged chunks, %" PRIu64 " messages without a channel\n", r.chunks_dropped,
                    r.messages_skipped);
      }
      return 0;
    }
    int rc = 0;
    for (const auto& f : files) {
      auto d = tactile::mcap::doctor(f);
      if (d.ok) {
        std::printf("%s: ok (%" PRIu64 " messages, %" PRIu64 " chunks)\n", f.c_str(), d.messages, d.chunks);
      } else {
        rc = 1;
        std::printf("%s: %zu problem%s\n", f.c_str(), d.problems.size(), d.problems.size() == 1 ? "" : "s");
        for (const auto& p : d.problems) std::printf("  - %s\n", p.c_str());
      }
    }
    return rc;
  });
}
