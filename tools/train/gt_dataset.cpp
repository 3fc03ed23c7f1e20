// tactile-gt-dataset: a stopgap until `tactile dataset` (issue 3) lands - writes a labelled dataset from the
// simulator's ground-truth fields (tactile::sim EpisodeGenerator, rendering off), so the shipped models can be
// reproduced. The proper tool renders and tracks (the fields the services see); this one skips that.
#include <CLI/CLI.hpp>

#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/progress.hpp"
#include "tactile/dataset/dataset.hpp"
#include "tactile/sim/episode.hpp"

int main(int argc, char** argv) {
  using namespace tactile;
  CLI::App app{"Write a tactile dataset of simulated ground-truth fields (stopgap for `tactile dataset`)."};
  std::string out;
  int per_class = 950, held = 100;
  uint64_t seed = 1;
  app.add_option("--out,-o", out, "dataset file to write")->required();
  app.add_option("--per-class", per_class, "windows per class on training objects (9:1 train/validation)")
      ->capture_default_str();
  app.add_option("--held-out-per-class", held, "windows per class on held-out objects")->capture_default_str();
  app.add_option("--seed", seed, "base seed")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  log::init("tactile-gt-dataset");
  try {
    std::vector<dataset::Sample> samples;
    sim::SimConfig cfg;
    cfg.render_images = false;
    ProgressBar bar("generate", static_cast<uint64_t>((per_class + held) * kNumEventClasses));
    for (int set = 0; set < 2; ++set) {
      sim::EpisodeOptions opt;
      opt.objects = set == 0 ? sim::ObjectSet::Training : sim::ObjectSet::HeldOut;
      sim::EpisodeGenerator gen(cfg, opt);
      const int n = set == 0 ? per_class : held;
      for (int c = 0; c < kNumEventClasses; ++c)
        for (int i = 0; i < n; ++i) {
          const uint64_t s = seed * 1000003ull + static_cast<uint64_t>(set) * 100000 + static_cast<uint64_t>(c) * 10000 +
                             static_cast<uint64_t>(i);
          auto ep = gen.generate(static_cast<EventClass>(c), s);
          dataset::Sample x;
          x.label = ep.label;
          x.seed = s;
          x.object = ep.script.object.name;
          x.split = set == 0 ? dataset::Split::Train : dataset::Split::HeldOut;
          x.frames = ep.window_fields();
          samples.push_back(std::move(x));
          bar.tick();
        }
    }
    bar.finish();
    dataset::assign_validation_split(samples, 7, 0.1);
    dataset::Writer w(out, {{"generator", "tactile-gt-dataset (tactile::sim EpisodeGenerator, render off)"},
                            {"source", "ground_truth"},
                            {"per_class", std::to_string(per_class)},
                            {"held_out_per_class", std::to_string(held)},
                            {"seed", std::to_string(seed)}});
    for (const auto& s : samples) w.add(s);
    w.close();
    spdlog::info("wrote {} windows to {}", samples.size(), out);
    return 0;
  } catch (const InvalidInput& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
