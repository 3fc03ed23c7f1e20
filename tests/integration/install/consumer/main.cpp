// consumer MODEL.tnn SCRATCH_DIR: uses three installed libraries the way a lab's own program would. Classifies a
// window of still fields with the model (tactile::nn), writes and reads back a one-window dataset
// (tactile::dataset), and round-trips a field through the DDS message type (tactile::dds, the generated Fast DDS
// types; no participant, no traffic). Prints one line per part; exits 1 on any mismatch or error.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <vector>

#include "tactile/dataset/dataset.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/qos.hpp"
#include "tactile/nn/nn.hpp"
#include "tactile_msgs/msg/DisplacementField.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer MODEL.tnn SCRATCH_DIR\n");
    return 2;
  }
  try {
    const auto clf = tactile::nn::load_classifier(argv[1]);
    const auto& in = clf->spec().input;
    const std::vector<tactile::Field> window(static_cast<size_t>(in.n_in), tactile::Field(in.rows, in.cols));
    const auto p = clf->probabilities(window);
    std::printf("nn: %s, %zu classes, still window -> %s\n", clf->spec().arch.c_str(), p.size(),
                std::string(tactile::event_name(clf->classify(window))).c_str());

    tactile::dataset::Sample s;
    s.object = "consumer";
    s.frames.assign(3, tactile::Field(30, 30));
    s.frames[1].dx[7] = 1.5f;
    const auto file = std::filesystem::path(argv[2]) / "one.tds";
    tactile::dataset::write_dataset(file, {{{"generator", "consumer"}}, {s}});
    size_t n = 0;
    tactile::dataset::for_each_sample(file, [&](tactile::dataset::Sample& r) { n += r == s; });
    if (n != 1) throw std::runtime_error("dataset round trip lost the window");
    std::printf("dataset: wrote and read back 1 window\n");

    tactile::dds::FieldMeta meta;
    meta.sensor = "left";
    const tactile_msgs::msg::DisplacementField m = tactile::dds::to_msg(s.frames[1], meta);
    if (tactile::dds::from_msg(m).dx != s.frames[1].dx) throw std::runtime_error("field message round trip differs");
    std::printf("dds: field message round trip, sensor QoS %s\n",
                tactile::dds::describe(tactile::dds::qos(tactile::dds::QosPreset::Sensor)).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
