// tactile sim: pictures and videos of the FingerVision simulator (contact sheets per class, videos with
// ground truth), and the object sets.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "pictures.hpp"
#include "tactile/cli/event_classes.hpp"
#include "tactile/cli/main.hpp"
#include "tactile/core/error.hpp"
#include "tactile/sim/episode.hpp"

namespace {

using namespace tactile;

std::vector<EventClass> parse_classes(const std::vector<std::string>& names) {
  auto out = cli::event_classes(names, "--class");
  if (out.empty()) throw InvalidInput("--class: give at least one class or 'all'");
  return out;
}

struct Common {
  std::string size = "640x480";
  std::string preset = "typical";
  std::string object_set = "training";
  bool mono = false;
  uint64_t seed = 1;

  void add(CLI::App& app) {
    app.add_option("--size", size, "image size: 640x480 (the paper's sensor, 180 markers) or 320x240")
        ->check(CLI::IsMember({"640x480", "320x240"}))
        ->capture_default_str();
    app.add_option("--preset", preset,
                   "render preset: clean (flat scene, no noise), typical (like the real sensor), worst (fast "
                   "moving scene, glare, shadows, fingers, lens distortion, noise, blur)")
        ->check(CLI::IsMember({"clean", "typical", "worst"}))
        ->capture_default_str();
    app.add_option("--objects", object_set, "object set: training, held_out or all")
        ->check(CLI::IsMember({"training", "held_out", "all"}))
        ->capture_default_str();
    app.add_flag("--mono", mono, "render mono8 instead of bgr8");
    app.add_option("--seed", seed, "seed of the episodes (same seed, same pictures)")->capture_default_str();
  }
  sim::EpisodeGenerator generator(bool render = true) const {
    sim::SimConfig cfg;
    cfg.render_images = render;
    cfg.sensor = size == "320x240" ? sim::SensorModel::fv320() : sim::SensorModel::fv640();
    cfg.render = sim::RenderOptions::preset(preset);
    cfg.render.encoding = mono ? sim::Encoding::Mono8 : sim::Encoding::Bgr8;
    cfg.seed = seed;
    sim::EpisodeOptions eo;
    eo.objects = sim::parse_object_set(object_set);
    return sim::EpisodeGenerator(cfg, eo);
  }
};

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("tactile sim", [&] {
    CLI::App app{
        "The FingerVision simulator: contact sheets and videos of simulated contact events.\n"
        "Episodes: 10 frames at rest (a tracker's reference), 20 frames of approach and press, then the\n"
        "labelled 1 s window (30 frames at 30 Hz) of one of the paper's 7 classes:\n"
        "  translational_slip rotational_slip rolling stable noncontact making_contact breaking_contact\n"
        "See docs/simulation.md for the physics and the object sets."};
    app.require_subcommand(1);

    Common sheet_common;
    std::vector<std::string> sheet_classes{"all"};
    std::string sheet_dir;
    simtool::SheetOptions so;
    auto* sheet = app.add_subcommand("sheet", "write a contact sheet PNG per class (raw frames, ground-truth arrows "
                                              "and HSV fields over the window, like the paper's figures)");
    sheet->add_option("-c,--class", sheet_classes, "class name or id, or 'all' (repeatable)")->capture_default_str();
    sheet->add_option("-o,--output", sheet_dir, "output folder (sheet_<class>.png)")->required();
    sheet->add_option("--episodes", so.episodes, "episodes per class")->check(CLI::Range(1, 8))->capture_default_str();
    sheet->add_option("--columns", so.columns, "frames per episode")->check(CLI::Range(2, 30))->capture_default_str();
    sheet->add_option("--tile-width", so.tile_width, "width of one picture, px")
        ->check(CLI::Range(80, 640))
        ->capture_default_str();
    sheet->add_flag("--tracked", so.tracked,
                    "add a row with the fields the run-time tracking pipeline measures on the frames");
    sheet_common.add(*sheet);

    Common video_common;
    std::vector<std::string> video_classes{"all"};
    std::string video_file, truth_file;
    bool worst = false, quiet = false;
    simtool::VideoOptions vo;
    auto* video = app.add_subcommand("video", "write a video of simulated episodes (and optionally their ground truth)");
    video->add_option("-o,--output", video_file, "output video: .avi (MJPG) or .mp4/.m4v (mp4v)")->required();
    video->add_option("-c,--class", video_classes, "class name or id, or 'all' (repeatable)")->capture_default_str();
    video->add_option("--episodes", vo.episodes_per_class, "episodes per class")
        ->check(CLI::Range(1, 10000))
        ->capture_default_str();
    video->add_flag("--worst", worst, "the simulator's worst conditions (same as --preset worst)");
    video->add_option("--truth", truth_file,
                      "also write the ground truth as CSV: frame,episode,label,in_window,marker,ref_x,ref_y,x,y,visible");
    video->add_flag("-q,--quiet", quiet, "no progress bar");
    video_common.add(*video);

    auto* list = app.add_subcommand("objects", "list the training and held-out object sets");

    Common describe_common;
    std::string describe_class;
    std::vector<uint64_t> describe_seeds;
    auto* describe = app.add_subcommand(
        "describe", "print what happens in the episodes of a class and seeds (a dataset window's label and seed, e.g. "
                    "from tactile eval --errors; --objects held_out for held-out windows)");
    describe->add_option("-c,--class", describe_class, "class name or id")->required();
    describe->add_option("seeds", describe_seeds, "episode seeds")->required();
    bool describe_fields = false;
    describe->add_flag("--fields", describe_fields,
                       "also render the episode, run the tracking pipeline as the dataset tool does, and print per "
                       "window frame the largest true and tracked displacement, their RMS difference and the "
                       "tracker's markers and status");
    std::string describe_picture;
    describe->add_option("--picture", describe_picture,
                         "with --fields: write the worst-tracked frame of each episode as PNG (SEED is appended to "
                         "the name: worst.png -> worst_<seed>.png)");
    int describe_markers = 0;
    describe->add_option("--markers", describe_markers,
                         "with --fields: for the N window frames whose field is farthest from the field of the true "
                         "markers, list the reference markers whose displacement is more than 1 px off their true "
                         "marker's (or that stand for no marker): true marker, visible, the tracker's verdict "
                         "(tracked, filled, replaced by the consistency check, lost, refound, kept, trusted), "
                         "displacement, position and reference errors px, disc correlation at the tracked position, "
                         "the neighbours' fit residual and spread px");
    describe_common.add(*describe);

    tactile::cli::parse(app, argc, argv);

    if (*sheet) {
      auto gen = sheet_common.generator();
      so.seed = sheet_common.seed;
      for (const EventClass c : parse_classes(sheet_classes)) {
        const auto path = simtool::write_sheet(gen, c, so, sheet_dir);
        std::printf("%s\n", path.c_str());
      }
    } else if (*video) {
      if (worst) video_common.preset = "worst";
      auto gen = video_common.generator();
      vo.seed = video_common.seed;
      vo.truth_csv = truth_file;
      vo.quiet = quiet;
      const int frames = simtool::write_video(gen, parse_classes(video_classes), vo, video_file);
      std::printf("%s: %d frames (%.1f s at 30 Hz)%s%s\n", video_file.c_str(), frames, frames / 30.0,
                  truth_file.empty() ? "" : ", ground truth in ", truth_file.c_str());
    } else if (*describe) {
      auto gen = describe_common.generator(/*render=*/describe_fields);
      const auto classes = parse_classes({describe_class});
      if (classes.size() != 1) throw InvalidInput("describe: --class names one class, not '" + describe_class + "'");
      for (const uint64_t s : describe_seeds) {
        const auto ep = gen.generate(classes.front(), s);
        std::printf("%llu: %s\n", static_cast<unsigned long long>(s), ep.script.description.c_str());
        if (describe_fields) {
          std::filesystem::path pic;
          if (!describe_picture.empty()) {
            const std::filesystem::path base(describe_picture);
            pic = base.parent_path() / (base.stem().string() + "_" + std::to_string(s) + base.extension().string());
          }
          simtool::print_tracked_fields(ep, pic, describe_markers);
        } else if (!describe_picture.empty() || describe_markers > 0) {
          throw InvalidInput("describe: --picture and --markers need --fields");
        }
      }
    } else if (*list) {
      for (const auto set : {sim::ObjectSet::Training, sim::ObjectSet::HeldOut}) {
        std::printf("%s:\n", sim::object_set_name(set));
        for (const auto& o : sim::objects(set)) {
          std::printf("  %-16s %-9s size %5.1f mm  length %4.0f mm  hardness %.2f  friction %.2f\n", o.name.c_str(),
                      sim::shape_name(o.shape), o.size_mm, o.length_mm, o.hardness, o.friction);
        }
      }
    }
    return 0;
  });
}
