// inference-offline: the offline side of the service parity test.
//   inference-offline windows DIR --count K [--seed S]   writes K synthetic 30-frame windows DIR/w<k>.csv (authors' CSV)
//   inference-offline classify MODEL CSV...              for each window: the model on the last N_in frames of the
//                                                        stride-resampled window (as training reads a dataset
//                                                        sample), one JSON line {"class_id":..,"probabilities":[..]}
#include <cstdio>
#include <filesystem>

#include "../../unit/classifier/test_models.hpp"
#include "tactile/cli/main.hpp"
#include "tactile/dataset/csv.hpp"
#include "tactile/dataset/dataset.hpp"
#include "tactile/nn/nn.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("inference-offline", [&] {
    CLI::App app{"Offline reference for the inference parity test."};
    app.require_subcommand(1);
    auto* win = app.add_subcommand("windows", "write synthetic windows as authors' CSV files");
    std::string dir;
    int count = 4;
    uint32_t seed = 10;
    win->add_option("dir", dir)->required();
    win->add_option("--count", count)->capture_default_str();
    win->add_option("--seed", seed)->capture_default_str();
    auto* cls = app.add_subcommand("classify", "classify windows offline");
    std::string model;
    std::vector<std::string> files;
    cls->add_option("model", model)->required();
    cls->add_option("csv", files)->required();
    CLI11_PARSE(app, argc, argv);
    if (win->parsed()) {
      std::filesystem::create_directories(dir);
      for (int k = 0; k < count; ++k) {
        std::vector<tactile::Field> frames;
        for (int n = 0; n < 30; ++n) frames.push_back(tactile::test::synthetic_field(n + 7 * k, seed + static_cast<uint32_t>(k)));
        tactile::dataset::write_authors_csv(std::filesystem::path(dir) / ("w" + std::to_string(k) + ".csv"), frames);
      }
      return 0;
    }
    const auto clf = tactile::nn::load_classifier(model);
    for (const auto& f : files) {
      const auto frames = tactile::dataset::read_authors_csv(f);
      const auto window = tactile::dataset::resample(frames, clf->spec().input.stride);
      const auto p = clf->probabilities(window);
      std::printf("{\"class_id\":%d,\"probabilities\":[", static_cast<int>(clf->classify(window)));
      for (size_t c = 0; c < p.size(); ++c) std::printf("%s%.9g", c ? "," : "", static_cast<double>(p[c]));
      std::printf("]}\n");
    }
    return 0;
  });
}
