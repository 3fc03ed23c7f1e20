// inference-make-test-models DIR: writes small models with seeded random weights (tactile::nn API) for the
// inference integration tests and benchmark: DIR/lstm.tnn (classifier, N_in 12, stride 2) and
// DIR/pixelmotionnet.tnn (predictor, N_in 10, trained horizons 5). Random weights: plumbing, not accuracy.
#include <cstdio>
#include <filesystem>

#include "../../unit/classifier/test_models.hpp"
#include "tactile/cli/main.hpp"

int main(int argc, char** argv) {
  return tactile::cli::run_main("inference-make-test-models", [&] {
    CLI::App app{"Write random-weight test models (lstm.tnn, pixelmotionnet.tnn) into a folder."};
    std::string dir;
    uint32_t seed = 1;
    int hidden = 16, channels = 4;
    app.add_option("dir", dir, "output folder")->required();
    app.add_option("--seed", seed, "weight seed")->capture_default_str();
    app.add_option("--hidden", hidden, "LSTM hidden size (the shipped model: 128)")->capture_default_str();
    app.add_option("--channels", channels, "PixelMotionNet channels (the shipped model: 16)")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    std::filesystem::create_directories(dir);
    tactile::nn::write_model_file(std::filesystem::path(dir) / "lstm.tnn", tactile::test::random_lstm(seed, 12, hidden, 64));
    tactile::nn::write_model_file(std::filesystem::path(dir) / "pixelmotionnet.tnn",
                                  tactile::test::random_pixelmotionnet(seed + 1, 10, channels));
    std::printf("%s/lstm.tnn %s/pixelmotionnet.tnn\n", dir.c_str(), dir.c_str());
    return 0;
  });
}
