// tactile dataset: generate a labelled dataset of simulated contact events (through the real displacement
// pipeline by default), inspect a dataset file, and convert from and to the authors' CSV layout.
#include <cstdio>
#include <string>

#include "generate.hpp"
#include "tactile/cli/event_classes.hpp"
#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/dataset/csv.hpp"
#include "tactile/dataset/dataset.hpp"

namespace {

using namespace tactile;

void print_counts(const dataset::Dataset& d) {
  std::printf("%-20s %8s %10s %8s\n", "class", "train", "validation", "held_out");
  for (int c = 0; c < kNumEventClasses; ++c) {
    uint64_t n[3] = {0, 0, 0};
    for (const auto& s : d.samples)
      if (static_cast<int>(s.label) == c) ++n[static_cast<int>(s.split)];
    std::printf("%-20s %8llu %10llu %8llu\n", std::string(kEventNames[static_cast<size_t>(c)]).c_str(),
                static_cast<unsigned long long>(n[0]), static_cast<unsigned long long>(n[1]),
                static_cast<unsigned long long>(n[2]));
  }
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("tactile dataset", [&] {
    CLI::App app{
        "Generate a labelled dataset of the paper's 7 contact events from the FingerVision simulator, in the\n"
        "tactile::dataset format (docs/dataset-format.md): 30-frame windows at 30 Hz of 30x30 fields.\n"
        "By default every window goes through the real displacement pipeline (render -> tactile::tracking\n"
        "detect/track/interpolate), so training data is what the services see at run time; --source truth\n"
        "takes the simulator's ground-truth fields instead (much faster). Training-object windows get a\n"
        "stratified 9:1 train/validation split with a fixed seed; held-out objects get split held_out.\n"
        "Subcommands inspect a file and convert from/to the authors' CSV layout."};
    app.require_subcommand(0, 1);
    datagen::GenerateOptions go;
    std::string out, source = "pipeline", size = "640x480", preset = "typical";
    bool quiet = false;
    app.add_option("-o,--output", out, "dataset file to write (e.g. data/sim.tds)");
    app.add_option("--per-class", go.per_class, "windows per class on the training objects")->capture_default_str();
    app.add_option("--held-out-per-class", go.held_out_per_class, "windows per class on the held-out objects")
        ->capture_default_str();
    app.add_option("--validation", go.validation_fraction, "validation fraction of the training-object windows")
        ->capture_default_str();
    app.add_option("--source", source, "pipeline (render -> track -> interpolate) or truth (ground-truth fields)")
        ->check(CLI::IsMember({"pipeline", "truth"}))
        ->capture_default_str();
    app.add_option("--size", size, "camera size: 640x480 (the paper's sensor) or 320x240")
        ->check(CLI::IsMember({"640x480", "320x240"}))
        ->capture_default_str();
    app.add_option("--preset", preset, "render preset: clean, typical or worst")
        ->check(CLI::IsMember({"clean", "typical", "worst"}))
        ->capture_default_str();
    app.add_option("--seed", go.seed, "seed of the episodes")->capture_default_str();
    app.add_option("--split-seed", go.split_seed, "seed of the 9:1 split")->capture_default_str();
    app.add_option("-j,--threads", go.threads, "worker threads (the file is the same for any count)")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    std::vector<std::string> class_names;
    app.add_option("--classes", class_names,
                   "only these classes, comma-separated names or ids (e.g. the predictors' 4: translational_slip,"
                   "rotational_slip,stable,noncontact); each window is the same episode as in the full set")
        ->delimiter(',');
    app.add_flag("-q,--quiet", quiet, "no progress bar");

    std::string info_file;
    bool info_full = false;
    auto* info = app.add_subcommand("info", "print a dataset file's metadata and counts per class and split");
    info->add_option("file", info_file, "dataset file")->required();
    info->add_flag("--counts", info_full, "read every sample and count per class and split");

    std::string ex_file, ex_dir, ex_split;
    auto* ex = app.add_subcommand("export-csv", "write the windows as the authors' CSV files: DIR/<class id>/<n>.csv.gz");
    ex->add_option("file", ex_file, "dataset file")->required();
    ex->add_option("-o,--output", ex_dir, "output folder")->required();
    ex->add_option("--split", ex_split, "only this split: train, validation or held_out");

    std::string im_dir, im_file;
    uint64_t im_seed = 1;
    auto* im = app.add_subcommand("import-csv", "read a folder in the authors' CSV layout into a dataset file");
    im->add_option("folder", im_dir, "folder with <class>/<name>.csv(.gz) files")->required();
    im->add_option("-o,--output", im_file, "dataset file to write")->required();
    im->add_option("--split-seed", im_seed, "seed of the 9:1 split")->capture_default_str();

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e) == 0 ? 0 : 2;  // help: 0; bad usage: 2 (CLI11 printed the message)
    }

    if (*info) {
      const auto s = dataset::read_summary(info_file);
      std::printf("%s: format v%u, %llu samples in %llu chunks, %.1f MB\n", info_file.c_str(), s.version,
                  static_cast<unsigned long long>(s.samples), static_cast<unsigned long long>(s.chunks),
                  static_cast<double>(s.file_bytes) / 1e6);
      for (const auto& [k, v] : s.metadata) std::printf("  %s: %s\n", k.c_str(), v.c_str());
      if (info_full) print_counts(dataset::read_dataset(info_file));
      return 0;
    }
    if (*ex) {
      const auto d = dataset::read_dataset(ex_file);
      std::vector<dataset::Sample> chosen;
      std::optional<dataset::Split> only;
      if (!ex_split.empty()) {
        only = dataset::split_from_name(ex_split);
        if (!only) throw InvalidInput("--split '" + ex_split + "' is not train, validation or held_out");
      }
      for (const auto& s : d.samples)
        if (!only || s.split == *only) chosen.push_back(s);
      const auto files = dataset::export_authors_folder(ex_dir, chosen);
      std::printf("%zu windows written under %s\n", files.size(), ex_dir.c_str());
      return 0;
    }
    if (*im) {
      dataset::Dataset d;
      d.samples = dataset::import_authors_folder(im_dir);
      dataset::assign_validation_split(d.samples, im_seed);
      d.metadata = {{"generator", "tactile dataset import-csv"}, {"source", im_dir}, {"split_seed", std::to_string(im_seed)}};
      dataset::write_dataset(im_file, d);
      std::printf("%zu windows from %s -> %s\n", d.samples.size(), im_dir.c_str(), im_file.c_str());
      print_counts(d);
      return 0;
    }
    if (out.empty()) throw InvalidInput("give -o FILE (or a subcommand: info, export-csv, import-csv; see --help)");
    go.source = source == "truth" ? datagen::Source::GroundTruth : datagen::Source::Pipeline;
    go.sensor = size == "320x240" ? sim::SensorModel::fv320() : sim::SensorModel::fv640();
    go.render = sim::RenderOptions::preset(preset);
    go.preset = preset;
    go.progress = !quiet;
    go.classes = cli::event_classes(class_names, "--classes");
    for (int i = 0; i < argc; ++i) go.command_line += (i ? " " : "") + std::string(argv[i]);
    const auto rep = datagen::generate_dataset(go, out);
    std::printf("%s: %llu windows (%llu validation, %llu held-out) in %.1f s from %s\n", out.c_str(),
                static_cast<unsigned long long>(rep.samples), static_cast<unsigned long long>(rep.validation),
                static_cast<unsigned long long>(rep.held_out), rep.seconds, source.c_str());
    if (rep.unmeasured_frames > 0) {
      std::fprintf(stderr, "tactile dataset: warning: %llu window frames had no pipeline measurement (stored as 0)\n",
                   static_cast<unsigned long long>(rep.unmeasured_frames));
    }
    return 0;
  });
}
