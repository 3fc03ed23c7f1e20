#pragma once
// Sources of contact events and forecasts for the in-process experiments. The real ones are the classifier
// and predictor (services, or their libraries in tools/grasp); GroundTruthEventSource is a STAND-IN that reads
// the simulation's ground-truth event class and friction utilisation from the ContactState, with a latency
// like the classifier's window. Results obtained with it are not the paper's (learned) results.
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "tactile/grasp/controller.hpp"
#include "tactile/sim/contact.hpp"

namespace tactile::grasp {

class EventSource {
 public:
  virtual ~EventSource() = default;
  /// Shown in reports ("ground truth stand-in", "lstm + pixelmotionnet").
  virtual std::string name() const = 0;
  /// True for stand-ins that read simulation truth instead of recognising events from tactile images.
  virtual bool is_stand_in() const = 0;
  /// The controller of the next trial, before reset(): a source may skip work the controller will not read
  /// (events in open loop without slip reaction, forecasts without the predicted reaction).
  virtual void configure_trial(const ControllerConfig& config) { (void)config; }
  /// A new trial.
  virtual void reset(uint64_t seed) = 0;
  /// Feeds the contact state of one sensor at time t (s, the simulation clock, called at the simulation
  /// rate for every sensor); appends the decisions made at this time.
  virtual void observe(const sim::ContactState& state, double t, std::vector<EventInput>& events,
                       std::vector<ForecastInput>& forecasts) = 0;
};

struct TruthSourceParams {
  /// Decisions per second and sensor (the paper's classifier runs on a 30 Hz stream with stride 2).
  double rate_hz = 15.0;
  /// Age of the state a decision describes, s (a classifier's window lags the contact).
  double latency_s = 0.3;
  /// Forecasts: horizons and their spacing (PixelMotionNet: 5 frames at 15 Hz).
  bool forecasts = true;
  int horizons = 5;
  double horizon_step_s = 1.0 / 15.0;
  /// Friction utilisation trend over this span predicts slip (u(t+h) = u + h du/dt >= 1).
  double trend_span_s = 0.1;
  void validate() const;
};

/// STAND-IN event source: ground-truth classes from ContactState.event_class; forecasts by extrapolating
/// the friction utilisation max(|Q|/(mu N), |T|/T_max) of the state. Deterministic.
class GroundTruthEventSource : public EventSource {
 public:
  explicit GroundTruthEventSource(TruthSourceParams params = {});
  std::string name() const override { return "ground-truth stand-in (simulation truth, not a learned model)"; }
  bool is_stand_in() const override { return true; }
  void reset(uint64_t seed) override;
  void observe(const sim::ContactState& state, double t, std::vector<EventInput>& events,
               std::vector<ForecastInput>& forecasts) override;

  /// Friction utilisation of a contact state: max(|Q| / (mu N), |T| / T_max); 0 without contact.
  static double utilisation(const sim::ContactState& s, bool* rotational = nullptr);

 private:
  struct Track {
    std::deque<std::pair<double, sim::ContactState>> history;
    double next_emit = 0.0;
  };
  const sim::ContactState* at(const Track& tr, double t) const;
  TruthSourceParams params_;
  std::map<std::string, Track> tracks_;
};

}  // namespace tactile::grasp
