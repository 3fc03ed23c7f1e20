#include "generate.hpp"

#include <algorithm>
#include <atomic>
#include <optional>
#include <thread>
#include <vector>

#include "tactile/core/error.hpp"
#include "tactile/core/hash.hpp"
#include "tactile/core/progress.hpp"
#include "tactile/core/time.hpp"
#include "tactile/dataset/dataset.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/tracking/pipeline.hpp"

namespace tactile::datagen {
namespace {

struct Job {
  int set = 0;  // 0 training objects, 1 held-out
  int cls = 0;
  int j = 0;
  dataset::Split split = dataset::Split::Train;
};

// One worker's simulators and pipeline.
struct Worker {
  sim::EpisodeGenerator train, held;
  Source source;
  Worker(const sim::SimConfig& cfg, Source s)
      : train(cfg, sim::EpisodeOptions{}),
        held(cfg,
             [] {
               sim::EpisodeOptions o;
               o.objects = sim::ObjectSet::HeldOut;
               return o;
             }()),
        source(s) {}

  dataset::Sample make(const Job& job, uint64_t base_seed, uint64_t& unmeasured) {
    const uint64_t seed = sample_seed(base_seed, job.set, job.cls, job.j);
    auto& gen = job.set == 0 ? train : held;
    const sim::Episode ep = gen.generate(static_cast<EventClass>(job.cls), seed);
    dataset::Sample s;
    s.label = static_cast<EventClass>(job.cls);
    s.split = job.split;
    s.object = ep.script.object.name;
    s.seed = seed;
    s.rate_hz = 30.f;
    if (source == Source::GroundTruth) {
      s.frames = ep.window_fields();
      return s;
    }
    // The run-time pipeline: the tracker takes its reference over the lead-in frames at rest.
    tracking::Pipeline pipeline;
    tracking::FrameResult r;
    for (size_t i = 0; i < ep.images.size(); ++i) {
      pipeline.process(ep.images[i], r);
      if (static_cast<int>(i) < ep.window_begin) continue;
      if (r.stats.status == tracking::TrackingStatus::NoReference ||
          r.stats.status == tracking::TrackingStatus::BadInput) {
        ++unmeasured;
      }
      s.frames.push_back(r.field);
    }
    return s;
  }
};

}  // namespace

uint64_t sample_seed(uint64_t base, int set, int c, int j) {
  return splitmix64(splitmix64(base) ^ (static_cast<uint64_t>(set) << 56) ^ (static_cast<uint64_t>(c) << 40) ^
                  static_cast<uint64_t>(j));
}

void GenerateOptions::validate() const {
  if (per_class < 0 || per_class > 1000000)
    throw InvalidInput("--per-class " + std::to_string(per_class) + " outside 0..1000000");
  if (held_out_per_class < 0 || held_out_per_class > 1000000)
    throw InvalidInput("--held-out-per-class " + std::to_string(held_out_per_class) + " outside 0..1000000");
  if (per_class + held_out_per_class == 0) throw InvalidInput("nothing to generate: --per-class and --held-out-per-class are 0");
  if (!(validation_fraction >= 0 && validation_fraction <= 1))
    throw InvalidInput("--validation " + std::to_string(validation_fraction) + " outside 0..1");
  for (size_t i = 0; i < classes.size(); ++i) {
    if (!is_event_id(static_cast<int>(classes[i])))
      throw InvalidInput("--classes: class " + std::to_string(static_cast<int>(classes[i])) + " is not one of the 7");
    for (size_t j = 0; j < i; ++j)
      if (classes[j] == classes[i]) throw InvalidInput("--classes: " + std::string(event_name(classes[i])) + " given twice");
  }
  if (threads < 1 || threads > 64) throw InvalidInput("--threads " + std::to_string(threads) + " outside 1..64");
  sensor.validate();
  render.validate();
}

GenerateReport generate_dataset(const GenerateOptions& opt, const std::filesystem::path& path) {
  opt.validate();
  const int64_t t0 = monotonic_ns();
  // The stratified 9:1 split of the training-object windows, with the dataset library's own algorithm
  // (run on label-only stand-ins, so no window needs to stay in memory).
  std::vector<dataset::Sample> stubs;
  for (int j = 0; j < opt.per_class; ++j)
    for (int c = 0; c < kNumEventClasses; ++c) {
      dataset::Sample s;
      s.label = static_cast<EventClass>(c);
      stubs.push_back(std::move(s));
    }
  dataset::assign_validation_split(stubs, opt.split_seed, opt.validation_fraction);
  // Jobs interleave the classes, so any prefix of the file is balanced. The split is drawn over all 7 classes
  // (per class, with the class in the seed), so leaving classes out changes no other window.
  auto chosen = [&](int c) {
    return opt.classes.empty() ||
           std::find(opt.classes.begin(), opt.classes.end(), static_cast<EventClass>(c)) != opt.classes.end();
  };
  std::vector<Job> jobs;
  for (size_t k = 0; k < stubs.size(); ++k) {
    const int c = static_cast<int>(k % kNumEventClasses);
    if (chosen(c)) jobs.push_back({0, c, static_cast<int>(k / kNumEventClasses), stubs[k].split});
  }
  for (int j = 0; j < opt.held_out_per_class; ++j)
    for (int c = 0; c < kNumEventClasses; ++c)
      if (chosen(c)) jobs.push_back({1, c, j, dataset::Split::HeldOut});

  sim::SimConfig cfg;
  cfg.sensor = opt.sensor;
  cfg.render = opt.render;
  cfg.render_images = opt.source == Source::Pipeline;
  cfg.seed = opt.seed;

  dataset::Metadata meta{
      {"generator", "tactile dataset"},
      {"source", opt.source == Source::Pipeline ? "pipeline" : "ground_truth"},
      {"sensor", opt.sensor.name + " " + std::to_string(opt.sensor.width) + "x" + std::to_string(opt.sensor.height)},
      {"preset", opt.preset},
      {"seed", std::to_string(opt.seed)},
      {"split_seed", std::to_string(opt.split_seed)},
      {"validation_fraction", std::to_string(opt.validation_fraction)},
      {"per_class", std::to_string(opt.per_class)},
      {"held_out_per_class", std::to_string(opt.held_out_per_class)},
      {"episode", "10 frames at rest (tracker reference), 20 pre-frames, 30-frame window at 30 Hz"},
      {"field", "Lagrangian: cell (r,c) = displacement (px) of the gel point whose reference is grid point (r,c)"},
  };
  if (!opt.command_line.empty()) meta["command_line"] = opt.command_line;
  // Comma-separated names of a list (the metadata's lists).
  const auto joined = [](const auto& items, const auto& name_of) {
    std::string s;
    for (const auto& x : items) {
      if (!s.empty()) s += ',';
      s += name_of(x);
    }
    return s;
  };
  const auto object_name = [](const sim::ObjectProps& o) { return o.name; };
  if (!opt.classes.empty()) meta["classes"] = joined(opt.classes, [](EventClass c) { return event_name(c); });
  meta["training_objects"] = joined(sim::objects(sim::ObjectSet::Training), object_name);
  meta["held_out_objects"] = joined(sim::objects(sim::ObjectSet::HeldOut), object_name);

  dataset::Writer writer(path, meta);
  std::optional<ProgressBar> bar;
  if (opt.progress) bar.emplace("dataset", jobs.size());
  GenerateReport rep;
  std::vector<std::unique_ptr<Worker>> workers;
  for (int t = 0; t < opt.threads; ++t) workers.push_back(std::make_unique<Worker>(cfg, opt.source));
  const size_t batch = static_cast<size_t>(opt.threads) * 8;
  std::vector<dataset::Sample> out(batch);
  std::vector<uint64_t> unmeasured(static_cast<size_t>(opt.threads), 0);
  for (size_t b0 = 0; b0 < jobs.size(); b0 += batch) {
    const size_t n = std::min(batch, jobs.size() - b0);
    std::atomic<size_t> next{0};
    std::vector<std::exception_ptr> errors(static_cast<size_t>(opt.threads));
    auto work = [&](size_t t) {
      try {
        for (size_t k; (k = next.fetch_add(1)) < n;) out[k] = workers[t]->make(jobs[b0 + k], opt.seed, unmeasured[t]);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < static_cast<size_t>(opt.threads); ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
    for (size_t k = 0; k < n; ++k) {
      writer.add(out[k]);
      ++rep.samples;
      ++rep.per_class[static_cast<size_t>(out[k].label)];
      rep.validation += out[k].split == dataset::Split::Validation;
      rep.held_out += out[k].split == dataset::Split::HeldOut;
      out[k] = dataset::Sample{};
    }
    if (bar) bar->tick(n);
  }
  writer.close();
  if (bar) bar->finish();
  for (auto u : unmeasured) rep.unmeasured_frames += u;
  rep.seconds = static_cast<double>(monotonic_ns() - t0) * 1e-9;
  return rep;
}

}  // namespace tactile::datagen
