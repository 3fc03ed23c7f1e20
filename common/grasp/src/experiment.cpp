#include "tactile/grasp/experiment.hpp"

#include <cmath>
#include <random>

#include "tactile/core/error.hpp"
#include "tactile/core/time.hpp"

namespace tactile::grasp {
namespace {

class Runner {
 public:
  Runner(const GraspObject& object, ControllerConfig cfg, const ExperimentParams& p, EventSource& src, uint64_t seed)
      : p_(p), world_(p.world, object), ctl_(std::move(cfg)), src_(src) {
    src_.configure_trial(ctl_.config());
    src_.reset(seed);
    res_.object = object.name;
    res_.mode = ctl_.config().mode;
    res_.reaction = ctl_.config().reaction;
  }

  void apply(const ControllerOutput& o) {
    if (o.gripper) world_.command(*o.gripper);
    if (o.arm) world_.lift_to(o.arm->height_mm);
    if (ctl_.status().tightenings != tightenings_) {
      tightenings_ = ctl_.status().tightenings;
      res_.tighten_times_s.push_back(world_.time());
    }
  }

  void step() {
    world_.step(p_.dt_s);
    const double t = world_.time();
    if (t + 1e-9 >= next_gripper_) {
      next_gripper_ += 1.0 / p_.gripper_rate_hz;
      apply(ctl_.on_gripper(world_.reading()));
    }
    if (t + 1e-9 >= next_camera_) {
      next_camera_ += 1.0 / p_.camera_rate_hz;
      events_.clear();
      forecasts_.clear();
      const Stamp stamp = from_nanoseconds(static_cast<int64_t>(std::llround(t * 1e9)));
      for (int f = 0; f < 2; ++f) src_.observe(world_.contact(f, stamp), t, events_, forecasts_);
      for (const auto& e : events_) {
        if (p_.keep_log) res_.events.push_back(e);
        apply(ctl_.on_event(e));
      }
      for (const auto& fc : forecasts_) apply(ctl_.on_forecast(fc));
    }
    apply(ctl_.tick(t));
    const WorldState s = world_.state();
    if (s.dropped && res_.drop_time_s < 0) res_.drop_time_s = t;
    if (p_.keep_log) {
      TrialSample x;
      x.t = t;
      x.opening_mm = s.opening_mm;
      x.target_mm = s.target_opening_mm;
      x.force_n = s.normal_force_n;
      x.force_limit_n = s.force_limit_n;
      x.lift_mm = s.object_lift_mm;
      x.slide_mm = s.slide_mm;
      x.rotation_rad = s.rotation_rad;
      x.load_kg = s.load_kg;
      x.shear_ratio = std::max(s.shear_ratio, s.torque_ratio);
      x.phase = ctl_.phase();
      x.truth = s.truth;
      res_.log.push_back(x);
    }
  }

  TrialResult finish() {
    const WorldState s = world_.state();
    const auto& st = ctl_.status();
    res_.final_lift_mm = s.object_lift_mm;
    res_.dropped = s.dropped;
    res_.tightenings = st.tightenings;
    res_.slip_events = st.slip_events;
    res_.slip_forecasts = st.slip_forecasts;
    res_.final_force_n = s.normal_force_n;
    res_.final_phase = st.phase;
    res_.reason = st.reason;
    res_.weights_added = s.weights;
    return std::move(res_);
  }

  const ExperimentParams& p_;
  GraspWorld world_;
  GraspController ctl_;
  EventSource& src_;
  TrialResult res_;
  double next_gripper_ = 0.0, next_camera_ = 0.0;
  int tightenings_ = 0;
  std::vector<EventInput> events_;
  std::vector<ForecastInput> forecasts_;
};

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput("experiment parameters: " + what);
}

}  // namespace

void ExperimentParams::validate() const {
  world.validate();
  controller.validate();
  require(std::isfinite(dt_s) && dt_s > 0 && dt_s <= 0.05, "dt_s = " + std::to_string(dt_s) + " must be in (0, 0.05]");
  require(std::isfinite(gripper_rate_hz) && gripper_rate_hz > 0, "gripper_rate_hz must be > 0");
  require(std::isfinite(camera_rate_hz) && camera_rate_hz > 0, "camera_rate_hz must be > 0");
  require(std::isfinite(lift_success_fraction) && lift_success_fraction > 0 && lift_success_fraction <= 1,
          "lift_success_fraction must be in (0, 1]");
  require(std::isfinite(pre_grasp_margin_mm) && pre_grasp_margin_mm >= 0, "pre_grasp_margin_mm must be >= 0");
  require(std::isfinite(weight_kg) && weight_kg > 0, "weight_kg = " + std::to_string(weight_kg) + " must be > 0");
  require(std::isfinite(weight_offset_mm), "weight_offset_mm must be finite");
  require(std::isfinite(first_weight_s) && first_weight_s >= 0, "first_weight_s must be >= 0");
  require(std::isfinite(weight_interval_s) && weight_interval_s > 0, "weight_interval_s must be > 0");
  require(max_weights >= 1 && max_weights <= 1000, "max_weights = " + std::to_string(max_weights) + " must be in 1..1000");
  require(std::isfinite(initial_squeeze_mm), "initial_squeeze_mm must be finite");
}

double opening_noise(uint64_t seed, int object_index, int trial, double sigma_mm) {
  // Box-Muller on mt19937_64 (whose output the standard fixes), so every platform draws the same noise.
  std::mt19937_64 rng(seed * 1000003ULL + static_cast<uint64_t>(object_index) * 7919ULL + static_cast<uint64_t>(trial));
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) / 9007199254740993.0;
  const double u2 = static_cast<double>(rng() >> 11) / 9007199254740992.0;
  return sigma_mm * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

TrialResult run_contact_trial(const GraspObject& object, GraspMode mode, double opening_noise_mm,
                              const ExperimentParams& params, EventSource& source, uint64_t seed) {
  params.validate();
  ControllerConfig cfg = params.controller;
  cfg.mode = mode;
  const double measured = object.width_mm + opening_noise_mm;
  if (mode == GraspMode::OpenLoop) {
    cfg.reaction = SlipReaction::None;  // the paper's baseline: close to the measured opening, lift
  }
  const double pre = std::clamp(measured + params.pre_grasp_margin_mm, cfg.min_opening_mm + 1.0,
                                params.world.gripper.max_opening_mm);
  Runner r(object, cfg, params, source, seed);
  r.res_.opening_noise_mm = opening_noise_mm;
  r.apply(mode == GraspMode::OpenLoop ? r.ctl_.start(0.0, std::max(0.0, measured)) : r.ctl_.start(0.0, pre));
  const double limit_s = 30.0;
  while (r.world_.time() < limit_s) {
    r.step();
    const Phase ph = r.ctl_.phase();
    if (ph == Phase::Done || ph == Phase::Failed) break;
  }
  TrialResult res = r.finish();
  res.success = res.final_phase == Phase::Done && !res.dropped &&
                res.final_lift_mm >= params.lift_success_fraction * cfg.lift_height_mm;
  return res;
}

TrialResult run_weights_trial(const GraspObject& object, SlipReaction reaction, const ExperimentParams& params,
                              EventSource& source, uint64_t seed) {
  params.validate();
  ControllerConfig cfg = params.controller;
  cfg.mode = GraspMode::OpenLoop;  // the same initial opening for every reaction
  cfg.reaction = reaction;
  cfg.hold_time_s = 0.0;
  Runner r(object, cfg, params, source, seed);
  r.apply(r.ctl_.start(0.0, std::max(0.0, object.width_mm - params.initial_squeeze_mm)));
  double hold_start = -1.0;
  int added = 0;
  double end_s = 60.0;
  while (r.world_.time() < end_s) {
    r.step();
    const double t = r.world_.time();
    if (hold_start < 0 && r.ctl_.phase() == Phase::Holding) hold_start = t;
    if (r.ctl_.phase() == Phase::Failed) break;
    if (hold_start >= 0 && added < params.max_weights && !r.world_.state().dropped &&
        t >= hold_start + params.first_weight_s + added * params.weight_interval_s) {
      r.world_.add_weight(params.weight_kg, params.weight_offset_mm);
      ++added;
      if (added == params.max_weights) end_s = std::min(end_s, t + params.weight_interval_s);
    }
    if (r.res_.drop_time_s >= 0 && t > r.res_.drop_time_s + 0.5) break;
    if (hold_start < 0 && t > 20.0) break;  // never lifted
  }
  TrialResult res = r.finish();
  res.success = !res.dropped && hold_start >= 0;
  res.weights_held = hold_start < 0 ? 0 : (res.dropped ? std::max(0, res.weights_added - 1) : res.weights_added);
  return res;
}

std::vector<ContactExperimentRow> run_contact_experiment(const std::vector<GraspObject>& objects, int trials,
                                                         double sigma_mm, const ExperimentParams& params,
                                                         EventSource& source, uint64_t seed,
                                                         const std::function<void(int, int)>& progress) {
  require(trials >= 1, "trials = " + std::to_string(trials) + " must be >= 1");
  require(std::isfinite(sigma_mm) && sigma_mm >= 0, "sigma_mm = " + std::to_string(sigma_mm) + " must be >= 0");
  std::vector<ContactExperimentRow> rows;
  const int total = static_cast<int>(objects.size()) * trials;
  int done = 0;
  for (size_t i = 0; i < objects.size(); ++i) {
    ContactExperimentRow row;
    row.object = objects[i].name;
    row.trials = trials;
    for (int k = 0; k < trials; ++k) {
      const double noise = opening_noise(seed, static_cast<int>(i), k, sigma_mm);
      const uint64_t s = seed + i * 1000 + static_cast<uint64_t>(k);
      row.open_loop_success += run_contact_trial(objects[i], GraspMode::OpenLoop, noise, params, source, s).success;
      row.closed_loop_success += run_contact_trial(objects[i], GraspMode::ClosedLoop, noise, params, source, s).success;
      if (progress) progress(++done, total);
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace tactile::grasp
