#include "learned_source.hpp"

#include <cmath>

#include "tactile/core/error.hpp"
#include "tactile/core/hash.hpp"
#include "tactile/inference/classify.hpp"

namespace tactile::grasp_tool {
namespace {

sim::SimConfig camera_config(const LearnedSourceOptions& o) {
  sim::SimConfig cfg;
  cfg.sensor = sim::SensorModel::for_size(o.width, o.height);
  cfg.render = sim::RenderOptions::preset(o.preset);
  cfg.seed = o.scene_seed;
  return cfg;
}

int64_t to_ns(double t) { return static_cast<int64_t>(std::llround(t * 1e9)); }

}  // namespace

void LearnedSourceOptions::validate() const {
  if (!((width == 640 && height == 480) || (width == 320 && height == 240))) {
    throw InvalidInput("learned perception: the simulated camera renders 640x480 or 320x240, not " +
                       std::to_string(width) + "x" + std::to_string(height));
  }
  (void)sim::RenderOptions::preset(preset);  // throws InvalidInput naming a bad preset
  if (!(std::isfinite(camera_rate_hz) && camera_rate_hz > 0)) throw InvalidInput("learned perception: camera rate must be > 0");
  if (every < 1) throw InvalidInput("learned perception: every must be >= 1");
  if (!(std::isfinite(latency_s) && latency_s >= 0)) throw InvalidInput("learned perception: latency must be >= 0");
  if (horizons < 0 || horizons > 1000) throw InvalidInput("learned perception: horizons must be in 0..1000");
}

struct LearnedEventSource::Sensor {
  Sensor(const sim::SimConfig& cfg, const inference::WindowConfig& cw, const inference::WindowConfig& fw, int every)
      : camera(cfg), classify(cw, every), forecast(fw, every) {}
  sim::Simulator camera;
  tracking::Pipeline pipeline;
  tracking::FrameResult result;
  inference::EventStream classify;
  inference::EventStream forecast;
};

LearnedEventSource::LearnedEventSource(LearnedSourceOptions options) : options_(std::move(options)) {
  options_.validate();
  const auto cpath = inference::resolve_model_path(options_.classifier_model, "classifier");
  const auto ppath = inference::resolve_model_path(options_.predictor_model, "predictor");
  classifier_ = nn::load_classifier(cpath);
  predictor_ = nn::load_predictor(ppath);
  classifier_label_ = inference::model_label(cpath);
  predictor_label_ = inference::model_label(ppath);
  const int horizons =
      options_.horizons > 0 ? options_.horizons : inference::trained_horizons(predictor_->spec(), 5);
  forecaster_ = std::make_unique<inference::Forecaster>(predictor_, classifier_, horizons);
  inference::WindowConfig base;
  base.source_rate_hz = options_.camera_rate_hz;
  classifier_window_ = inference::window_for(classifier_->spec(), base);
  forecast_window_ = forecaster_->window_config(base);
}

LearnedEventSource::~LearnedEventSource() = default;

std::string LearnedEventSource::name() const {
  return "learned: " + classifier_label_ + " (events) + " + predictor_label_ + " -> " + classifier_label_ +
         " (forecasts), on simulated " + std::to_string(options_.width) + "x" + std::to_string(options_.height) +
         " " + options_.preset + " FingerVision images through the tracking pipeline";
}

void LearnedEventSource::configure_trial(const grasp::ControllerConfig& config) {
  // The controller acts on events only in closed loop or with a slip reaction, on forecasts only with the
  // predicted reaction: perception that nobody reads is not run (it would not change the trial).
  perceive_ = config.mode == grasp::GraspMode::ClosedLoop || config.reaction != grasp::SlipReaction::None;
  forecast_ = perceive_ && config.reaction == grasp::SlipReaction::Predicted;
}

void LearnedEventSource::reset(uint64_t seed) {
  seed_ = seed;
  sensors_.clear();
  pending_events_.clear();
  pending_forecasts_.clear();
}

LearnedEventSource::Sensor& LearnedEventSource::sensor(const std::string& name) {
  auto it = sensors_.find(name);
  if (it != sensors_.end()) return *it->second;
  auto cfg = camera_config(options_);
  cfg.seed = splitmix64(options_.scene_seed ^ splitmix64(seed_) ^ std::hash<std::string>{}(name));
  auto s = std::make_unique<Sensor>(cfg, classifier_window_, forecast_window_, options_.every);
  s->camera.reset(cfg.seed);
  return *sensors_.emplace(name, std::move(s)).first->second;
}

void LearnedEventSource::observe(const sim::ContactState& state, double t, std::vector<grasp::EventInput>& events,
                                 std::vector<grasp::ForecastInput>& forecasts) {
  // Decisions made earlier reach the orchestrator once their latency has passed.
  auto deliver = [t](auto& pending, auto& out) {
    size_t kept = 0;
    for (auto& p : pending) {
      if (p.first <= t + 1e-9) out.push_back(std::move(p.second));
      else pending[kept++] = std::move(p);
    }
    pending.resize(kept);
  };
  deliver(pending_events_, events);
  deliver(pending_forecasts_, forecasts);
  if (!perceive_) return;

  Sensor& s = sensor(state.sensor);
  sim::ContactState st = state;
  st.sensor = s.camera.sensor().name;
  const sim::Frame frame = s.camera.step(st, 1.0 / options_.camera_rate_hz);
  s.pipeline.process(frame.image, s.result);
  ++counters_.frames;
  const auto status = s.result.stats.status;
  if (status == tracking::TrackingStatus::NoReference || status == tracking::TrackingStatus::BadInput) {
    ++counters_.unmeasured;  // the displacement service publishes no field for such a frame either
    return;
  }
  const int64_t stamp = to_ns(t);
  const double arrive = t + options_.latency_s;
  if (auto step = s.classify.push(s.result.field, stamp); step.window) {
    const auto d = inference::classify(*classifier_, *step.window);
    grasp::EventInput e;
    e.sensor = state.sensor;
    e.cls = d.event;
    e.confidence = d.probabilities[static_cast<size_t>(d.event)];
    e.time_s = arrive;
    pending_events_.emplace_back(arrive, std::move(e));
    ++counters_.decisions;
  }
  if (!forecast_) return;
  if (auto step = s.forecast.push(s.result.field, stamp); step.window) {
    const auto r = forecaster_->run(*step.window, forecaster_->step_ns(forecast_window_));
    grasp::ForecastInput f;
    f.sensor = state.sensor;
    for (size_t h = 0; h < r.classes.size(); ++h) {
      f.classes.push_back(r.classes[h]);
      f.confidence.push_back(r.probabilities[h][static_cast<size_t>(r.classes[h])]);
    }
    f.time_s = arrive;
    pending_forecasts_.emplace_back(arrive, std::move(f));
    ++counters_.forecasts;
  }
}

}  // namespace tactile::grasp_tool
