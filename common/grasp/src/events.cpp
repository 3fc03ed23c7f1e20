#include "tactile/grasp/events.hpp"

#include <algorithm>
#include <cmath>

#include "tactile/core/error.hpp"
#include "tactile/sim/objects.hpp"

namespace tactile::grasp {

void TruthSourceParams::validate() const {
  auto bad = [](const std::string& w) { throw InvalidInput("ground-truth event source: " + w); };
  if (!(std::isfinite(rate_hz) && rate_hz > 0 && rate_hz <= 1000)) bad("rate_hz = " + std::to_string(rate_hz) + " must be in (0, 1000]");
  if (!(std::isfinite(latency_s) && latency_s >= 0 && latency_s < 10)) bad("latency_s = " + std::to_string(latency_s) + " must be in [0, 10)");
  if (horizons < 1 || horizons > 100) bad("horizons = " + std::to_string(horizons) + " must be in 1..100");
  if (!(std::isfinite(horizon_step_s) && horizon_step_s > 0)) bad("horizon_step_s must be > 0");
  if (!(std::isfinite(trend_span_s) && trend_span_s > 0)) bad("trend_span_s must be > 0");
}

GroundTruthEventSource::GroundTruthEventSource(TruthSourceParams params) : params_(params) { params_.validate(); }

void GroundTruthEventSource::reset(uint64_t) { tracks_.clear(); }

double GroundTruthEventSource::utilisation(const sim::ContactState& s, bool* rotational) {
  if (rotational) *rotational = false;
  if (!s.in_contact || s.normal_force_n <= 0.f || s.friction <= 0.f) return 0.0;
  const double q = std::hypot(s.shear_x_n, s.shear_y_n) / (s.friction * s.normal_force_n);
  const auto obj = sim::object_from_state(s);
  const double tmax = sim::max_torque_nm(obj, s.normal_force_n);
  const double r = tmax > 0 ? std::abs(s.torque_nm) / tmax : 0.0;
  if (rotational) *rotational = r > q;
  return std::max(q, r);
}

const sim::ContactState* GroundTruthEventSource::at(const Track& tr, double t) const {
  const sim::ContactState* best = nullptr;
  for (const auto& [ts, s] : tr.history) {
    if (ts <= t + 1e-9) best = &s;
    else break;
  }
  return best;
}

void GroundTruthEventSource::observe(const sim::ContactState& state, double t, std::vector<EventInput>& events,
                                     std::vector<ForecastInput>& forecasts) {
  auto& tr = tracks_[state.sensor];
  tr.history.emplace_back(t, state);
  const double keep = params_.latency_s + params_.trend_span_s + 0.5;
  while (!tr.history.empty() && tr.history.front().first < t - keep) tr.history.pop_front();
  if (t + 1e-9 < tr.next_emit) return;
  tr.next_emit = t + 1.0 / params_.rate_hz;
  const sim::ContactState* now = at(tr, t - params_.latency_s);
  if (now == nullptr) return;  // no window yet
  EventClass cls = is_event_id(now->event_class) ? static_cast<EventClass>(now->event_class) : EventClass::Noncontact;
  events.push_back({state.sensor, cls, 1.0, t});
  if (!params_.forecasts) return;
  const sim::ContactState* before = at(tr, t - params_.latency_s - params_.trend_span_s);
  bool rot = false;
  const double u = utilisation(*now, &rot);
  const double du = before ? (u - utilisation(*before)) / params_.trend_span_s : 0.0;
  ForecastInput f;
  f.sensor = state.sensor;
  f.time_s = t;
  for (int h = 1; h <= params_.horizons; ++h) {
    const double uh = u + std::max(0.0, du) * h * params_.horizon_step_s;
    const bool slip_ahead = now->in_contact && uh >= 1.0;
    f.classes.push_back(slip_ahead ? (rot ? EventClass::RotationalSlip : EventClass::TranslationalSlip) : cls);
    f.confidence.push_back(1.0);
  }
  forecasts.push_back(std::move(f));
}

}  // namespace tactile::grasp
