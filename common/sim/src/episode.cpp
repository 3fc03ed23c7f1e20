#include "tactile/sim/episode.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "tactile/core/error.hpp"

namespace tactile::sim {
namespace {

using Rng = std::mt19937_64;
constexpr double kPi = std::numbers::pi;

double uni(Rng& r, double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); }
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

}  // namespace

void EpisodeOptions::validate() const {
  if (!(std::isfinite(fps) && fps >= 5 && fps <= 240))
    throw InvalidInput("episode fps " + std::to_string(fps) + " outside 5..240");
  if (lead_in_frames < 0 || lead_in_frames > 1000)
    throw InvalidInput("episode lead_in_frames " + std::to_string(lead_in_frames) + " outside 0..1000");
  if (pre_frames < 0 || pre_frames > 1000)
    throw InvalidInput("episode pre_frames " + std::to_string(pre_frames) + " outside 0..1000");
  if (window_frames < 2 || window_frames > 1000)
    throw InvalidInput("episode window_frames " + std::to_string(window_frames) + " outside 2..1000");
  if (!(min_force_n > 0 && max_force_n >= min_force_n && max_force_n <= 50))
    throw InvalidInput("episode force range " + std::to_string(min_force_n) + ".." + std::to_string(max_force_n) +
                       " N must satisfy 0 < min <= max <= 50");
  if (static_cast<int>(objects) > static_cast<int>(ObjectSet::All))
    throw InvalidInput("episode object set id " + std::to_string(static_cast<int>(objects)) + " unknown");
}

Script make_script(EventClass label, const ObjectProps& object_in, const EpisodeOptions& opt, uint64_t seed) {
  opt.validate();
  object_in.validate();
  if (!is_event_id(static_cast<int>(label)))
    throw InvalidInput("make_script: event class id " + std::to_string(static_cast<int>(label)) + " unknown");
  Rng rng(seed * 0xD1B54A32D192ED03ull + static_cast<uint64_t>(label) * 1000003ull + 7);
  Script sc;
  sc.label = label;
  sc.object = object_in;
  sc.object.orientation_rad = uni(rng, 0, kPi);
  const ObjectProps& o = sc.object;
  const int n = opt.total_frames();
  const int w0 = opt.window_begin();
  const double dt = 1.0 / opt.fps;
  const double t_win = w0 * dt;             // time at which the window starts
  const double t_pre = opt.lead_in_frames * dt;  // end of the lead-in
  const double mu = o.friction;

  // Common draws.
  const double force = opt.min_force_n * std::pow(opt.max_force_n / opt.min_force_n, uni(rng, 0, 1));
  const double phi = uni(rng, -kPi, kPi);
  const cv::Point2d dir{std::cos(phi), std::sin(phi)};
  cv::Point2d c0{uni(rng, -6, 6), uni(rng, -4.5, 4.5)};
  const double wobble_f = uni(rng, 0.5, 2.0), wobble_p = uni(rng, 0, 2 * kPi), wobble_a = uni(rng, 0.01, 0.05);
  const double stick_frac = uni(rng, 0.0, 0.3);
  const double stick_phi = uni(rng, -kPi, kPi);
  const cv::Point2d stick_dir{std::cos(stick_phi), std::sin(stick_phi)};
  // Classes in contact when the window starts press during the pre-phase: approach, press, settle.
  const double pre_len = (w0 - opt.lead_in_frames) * dt;
  const double approach_end = t_pre + 0.3 * pre_len;
  const double press_end = t_pre + 0.8 * pre_len;
  const double approach_from = uni(rng, 12, 30);

  sc.states.assign(static_cast<size_t>(n), ContactState{});
  sc.cues.assign(static_cast<size_t>(n), SceneCue{});
  for (auto& s : sc.states) {
    s.object_name = o.name;
    s.object_shape = static_cast<uint8_t>(o.shape);
    s.object_hardness = static_cast<float>(o.hardness);
    s.friction = static_cast<float>(mu);
    s.center_x_mm = static_cast<float>(c0.x);
    s.center_y_mm = static_cast<float>(c0.y);
  }
  auto set_contact = [&](ContactState& s, double f, cv::Point2d c, cv::Point2d q, double torque, SlipState slip) {
    s.in_contact = f > 1e-3;
    s.normal_force_n = static_cast<float>(std::max(0.0, f));
    s.center_x_mm = static_cast<float>(c.x);
    s.center_y_mm = static_cast<float>(c.y);
    s.shear_x_n = static_cast<float>(s.in_contact ? q.x : 0);
    s.shear_y_n = static_cast<float>(s.in_contact ? q.y : 0);
    s.torque_nm = static_cast<float>(s.in_contact ? torque : 0);
    s.slip_state = static_cast<uint8_t>(s.in_contact ? slip : SlipState::None);
  };
  const bool pressed_at_start = label != EventClass::Noncontact && label != EventClass::MakingContact;
  // Pre-window part shared by the classes in contact at the window start.
  auto pre_press = [&](int i, double t) {
    auto& s = sc.states[static_cast<size_t>(i)];
    if (t <= approach_end || pre_len <= 0) {
      s.event_class = static_cast<uint8_t>(EventClass::Noncontact);
      sc.cues[static_cast<size_t>(i)].object_distance_mm =
          t <= t_pre ? -1.0 : approach_from * (1.0 - smoothstep((t - t_pre) / std::max(approach_end - t_pre, 1e-6))) + 0.5;
      return;
    }
    const double ramp = smoothstep((t - approach_end) / std::max(press_end - approach_end, 1e-6));
    const double f = force * ramp;
    set_contact(s, f, c0, stick_dir * (stick_frac * mu * f), 0.0, SlipState::Stick);
    s.event_class = static_cast<uint8_t>(ramp < 1 ? EventClass::MakingContact : EventClass::Stable);
    sc.cues[static_cast<size_t>(i)].object_distance_mm = 0;
  };

  std::string desc = std::string(event_name(label)) + " on " + o.name + " (" + shape_name(o.shape) + ")";
  desc += fmt(", F %.1f N", force);

  // Class-specific parameters.
  // Labelling: a window's label names what is happening at its end, inside the part the classifier reads
  // (the last N_in model frames; N_in 12 at stride 2 starts 0.23 s into the window). Making contact touches
  // in the last 0.65 s (before, a touch at 0.05 s with a short ramp was over before the classifier's first
  // frame: a "making contact" window that looked stable); breaking contact releases from 0.3 s on and is off
  // the gel by 0.85 s (so the window ends in the receding, decayed state).
  const double onset = label == EventClass::MakingContact ? uni(rng, 0.35, 0.85) : uni(rng, 0.3, 0.6);
  const double ramp_len = uni(rng, 0.08, 0.25);
  double slip_speed = uni(rng, 5, 30);              // mm/s
  const double omega = uni(rng, 0.6, 3.0);          // rad/s
  const int rot_sign = uni(rng, 0, 1) < 0.5 ? -1 : 1;
  const bool stick_slip = uni(rng, 0, 1) < 0.35;
  const double ss_period = uni(rng, 0.12, 0.3);
  const double load_onset = uni(rng, 0.0, 0.35);
  const double load_len = uni(rng, 0.1, 0.35);
  double event_len = uni(rng, 0.5, 2.0);             // duration of the event itself
  const double hover = uni(rng, 0, 1) < 0.6 ? uni(rng, 3, 35) : -1;
  const double hover_v = uni(rng, -15, 15);
  const double recede_v = uni(rng, 25, 60);
  const bool round = o.shape == ObjectShape::Sphere || o.shape == ObjectShape::Cylinder ||
                     o.shape == ObjectShape::Irregular;
  cv::Point2d roll_dir = dir;
  if (o.shape == ObjectShape::Cylinder || o.shape == ObjectShape::Edge) {
    // A cylinder rolls across its axis; an edge tips across its line.
    const double a = o.orientation_rad + kPi / 2 + (uni(rng, 0, 1) < 0.5 ? 0 : kPi) + uni(rng, -0.15, 0.15);
    roll_dir = {std::cos(a), std::sin(a)};
  }
  const double roll_speed = round ? uni(rng, 4, 18) : uni(rng, 6, 14);
  const bool roll_break = !round && uni(rng, 0, 1) < 0.5;

  // Slips and rolls go on to the end of the window (a slip that stopped 0.4 s before the end left a window
  // labelled slip whose newest frames are stable contact).
  if (label == EventClass::TranslationalSlip || label == EventClass::RotationalSlip)
    event_len = std::max(event_len, 1.05 - (load_onset + load_len));
  else if (label == EventClass::Rolling)
    event_len = std::max(event_len, 1.05 - 0.5 * load_onset);
  // Keep travelling contacts on the gel: at most 12 mm of travel in the window, the path centred.
  slip_speed = std::min(slip_speed, 12.0 / std::max(0.2, 1.0 - load_onset - load_len));
  if (label == EventClass::TranslationalSlip) {
    const double travel = slip_speed * std::min(event_len, 1.0);
    c0 = cv::Point2d{uni(rng, -2, 2), uni(rng, -2, 2)} - dir * (0.5 * std::min(travel, 10.0));
  } else if (label == EventClass::Rolling) {
    c0 = cv::Point2d{uni(rng, -2, 2), uni(rng, -2, 2)} - roll_dir * (0.5 * std::min(roll_speed, 10.0));
  }

  // Stable: in about half the episodes the grip changes during the window (a regrip: the gripper tightens, or
  // relaxes a little, on a held object): a step of normal force with no slip, which a grasp controller's own
  // tightenings produce and which must read as stable, not as slip. Drawn last, so the other classes' episodes
  // do not change.
  const bool regrip = uni(rng, 0, 1) < 0.5;
  const double drawn_gain = uni(rng, 0, 1) < 0.75 ? uni(rng, 1.2, 2.0) : uni(rng, 0.6, 0.85);
  const double regrip_gain = regrip ? drawn_gain : 1.0;  // 1: no regrip (the draws are made either way)
  const double regrip_at = uni(rng, 0.1, 0.75);
  const double regrip_len = uni(rng, 0.05, 0.2);

  switch (label) {
    case EventClass::TranslationalSlip:
      sc.direction = dir;
      desc += fmt(", direction %.0f deg", phi * 180 / kPi) + fmt(", v %.1f mm/s", slip_speed) +
              fmt(", load onset %.2f s", load_onset) + fmt(", gross slip from %.2f s", load_onset + load_len) +
              (stick_slip ? fmt(", stick-slip (period %.3f s)", ss_period) : "");
      break;
    case EventClass::RotationalSlip:
      sc.rotation_sign = rot_sign;
      desc += fmt(", omega %+.2f rad/s", rot_sign * omega) + fmt(", load onset %.2f s", load_onset) +
              fmt(", gross slip from %.2f s", load_onset + load_len) +
              (stick_slip ? fmt(", stick-slip (period %.3f s)", ss_period) : "");
      break;
    case EventClass::Rolling:
      sc.direction = roll_dir;
      desc += fmt(", direction %.0f deg", std::atan2(roll_dir.y, roll_dir.x) * 180 / kPi) +
              fmt(", v %.1f mm/s", roll_speed) + (roll_break ? ", tips over (contact breaks and remakes)" : "");
      break;
    case EventClass::MakingContact:
    case EventClass::BreakingContact:
      desc += fmt(", onset %.2f s", onset) + fmt(", ramp %.2f s", ramp_len);
      break;
    case EventClass::Noncontact:
      desc = std::string(event_name(label)) + " (" + o.name + (hover >= 0 ? fmt(" hovering %.0f mm away)", hover) : " absent)");
      break;
    case EventClass::Stable:
      sc.regrip_gain = regrip_gain;
      if (regrip)
        desc += fmt(", regrip x%.2f", regrip_gain) + fmt(" at %.2f s", regrip_at) + fmt(" over %.2f s", regrip_len);
      break;
  }
  sc.description = desc;

  for (int i = 0; i < n; ++i) {
    auto& s = sc.states[static_cast<size_t>(i)];
    auto& cue = sc.cues[static_cast<size_t>(i)];
    const double t = (i + 1) * dt;      // simulator time after this frame's step
    const double tw = t - t_win - dt;   // time since the window's first frame (0 at its first frame)
    const double wob = 1.0 + wobble_a * std::sin(2 * kPi * wobble_f * t + wobble_p);
    s.stamp = from_nanoseconds(static_cast<int64_t>(t * 1e9));
    if (i < w0 && pressed_at_start) {
      pre_press(i, t);
      continue;
    }
    if (i < w0 || label == EventClass::Noncontact) {
      s.event_class = static_cast<uint8_t>(EventClass::Noncontact);
      if (label == EventClass::MakingContact && i >= opt.lead_in_frames) {
        // Approaching: distance falls to 0 at the onset.
        const double t_on = t_win + onset;
        cue.object_distance_mm = approach_from * std::clamp((t_on - t) / std::max(t_on - t_pre, 1e-6), 0.0, 1.0) + 0.3;
      } else if (label == EventClass::Noncontact && hover >= 0 && i >= opt.lead_in_frames) {
        cue.object_distance_mm = std::max(2.0, hover + hover_v * (t - t_pre));
        s.center_x_mm = static_cast<float>(c0.x + 3 * std::sin(t));
      }
      if (label != EventClass::MakingContact || i < w0) {
        if (label == EventClass::MakingContact) s.event_class = static_cast<uint8_t>(EventClass::Noncontact);
        continue;
      }
    }
    s.event_class = static_cast<uint8_t>(label);
    switch (label) {
      case EventClass::Noncontact: break;
      case EventClass::MakingContact: {
        const double r = smoothstep((tw - onset) / ramp_len);
        const double f = force * r * wob;
        if (r <= 0) {
          cue.object_distance_mm = approach_from * std::clamp((onset - tw) / std::max(onset + t_win - t_pre, 1e-6), 0.0, 1.0) + 0.3;
          break;
        }
        set_contact(s, f, c0, stick_dir * (stick_frac * mu * f), 0.0, SlipState::Stick);
        cue.object_distance_mm = 0;
        break;
      }
      case EventClass::BreakingContact: {
        const double r = 1.0 - smoothstep((tw - onset) / ramp_len);
        const double f = force * r * wob;
        if (r <= 0) {
          cue.object_distance_mm = recede_v * (tw - onset - ramp_len) + 0.3;
          break;
        }
        set_contact(s, f, c0, stick_dir * (stick_frac * mu * f), 0.0, SlipState::Stick);
        cue.object_distance_mm = 0;
        break;
      }
      case EventClass::Stable: {
        const cv::Point2d c = c0 + dir * (0.15 * std::sin(2 * kPi * 0.3 * t));
        const double grip = 1.0 + (regrip_gain - 1.0) * smoothstep((tw - regrip_at) / regrip_len);
        set_contact(s, force * grip * wob, c, stick_dir * (stick_frac * mu * force), 0.0, SlipState::Stick);
        cue.object_distance_mm = 0;
        break;
      }
      case EventClass::TranslationalSlip: {
        // Load grows (partial slip: the rim slips first) to mu P, then gross slip at slip_speed.
        const double f = force * wob;
        const double q0 = stick_frac * mu * f * 0.3;
        const double lr = smoothstep((tw - load_onset) / load_len);
        const double t_slip = load_onset + load_len;
        double q = q0 + (mu * f - q0) * lr;
        SlipState slip = lr <= 0 ? SlipState::Stick : SlipState::PartialSlip;
        cv::Point2d c = c0;
        cv::Point2d v{0, 0};
        if (tw >= t_slip && tw <= t_slip + event_len) {
          const double ts = tw - t_slip;
          double travel = slip_speed * ts;
          slip = SlipState::GrossSlip;
          v = dir * slip_speed;
          if (stick_slip) {
            // Stick-slip: load saws between 0.75 mu P and mu P; the object jumps in the slip phases.
            const double ph = std::fmod(ts, ss_period) / ss_period;
            const bool slipping = ph > 0.7;
            q = mu * f * (slipping ? 1.0 - 0.25 * (ph - 0.7) / 0.3 : 0.75 + 0.25 * ph / 0.7);
            travel = slip_speed * (std::floor(ts / ss_period) * ss_period + (slipping ? (ph - 0.7) / 0.3 * ss_period : 0));
            slip = slipping ? SlipState::GrossSlip : SlipState::PartialSlip;
            v = slipping ? dir * (slip_speed / 0.3) : cv::Point2d{0, 0};
          }
          c = c0 + dir * travel;
        } else if (tw > t_slip + event_len) {
          c = c0 + dir * (slip_speed * event_len);
          slip = SlipState::Stick;
        }
        set_contact(s, f, c, dir * q, 0.0, slip);
        s.slip_velocity_x_mmps = static_cast<float>(v.x);
        s.slip_velocity_y_mmps = static_cast<float>(v.y);
        cue.object_distance_mm = 0;
        break;
      }
      case EventClass::RotationalSlip: {
        const double f = force * wob;
        const double tmax = max_torque_nm(o, f);
        const double lr = smoothstep((tw - load_onset) / load_len);
        const double t_slip = load_onset + load_len;
        double torque = rot_sign * tmax * (0.05 + 0.95 * lr);
        SlipState slip = lr <= 0 ? SlipState::Stick : SlipState::PartialSlip;
        double w = 0;
        if (tw >= t_slip && tw <= t_slip + event_len) {
          slip = SlipState::GrossSlip;
          w = rot_sign * omega;
          if (stick_slip) {
            const double ph = std::fmod(tw - t_slip, ss_period) / ss_period;
            const bool slipping = ph > 0.7;
            torque = rot_sign * tmax * (slipping ? 1.0 - 0.3 * (ph - 0.7) / 0.3 : 0.7 + 0.3 * ph / 0.7);
            w = slipping ? rot_sign * omega / 0.3 : 0.0;
            slip = slipping ? SlipState::GrossSlip : SlipState::PartialSlip;
          }
        }
        set_contact(s, f, c0, stick_dir * (0.1 * stick_frac * mu * f), torque, slip);
        s.slip_angular_velocity_radps = static_cast<float>(w);
        cue.object_distance_mm = 0;
        break;
      }
      case EventClass::Rolling: {
        const double f0 = force * wob;
        const double tr = std::max(0.0, tw - load_onset * 0.5);
        const double travel = roll_speed * std::min(tr, event_len);
        const cv::Point2d c = c0 + roll_dir * travel;
        double f = f0;
        if (!round) {
          // Tipping over an edge or a face: the load dips as the patch moves across, maybe to a break.
          const double ph = std::clamp(tr / std::max(0.3, std::min(event_len, 0.9)), 0.0, 1.0);
          f = f0 * (1.0 - (roll_break ? 1.05 : 0.6) * std::sin(kPi * ph));
          if (f <= 0.02 * f0) {
            s.event_class = static_cast<uint8_t>(label);
            cue.object_distance_mm = 0.5;
            s.center_x_mm = static_cast<float>(c.x);
            s.center_y_mm = static_cast<float>(c.y);
            break;
          }
        }
        set_contact(s, f, c, roll_dir * (0.03 * mu * f), 0.0, tr > 0 ? SlipState::Rolling : SlipState::Stick);
        cue.object_distance_mm = 0;
        break;
      }
    }
  }
  return sc;
}

std::vector<Field> Episode::window_fields() const {
  std::vector<Field> out;
  for (size_t i = static_cast<size_t>(window_begin); i < truth.size(); ++i) out.push_back(truth[i].field);
  return out;
}

EpisodeGenerator::EpisodeGenerator(SimConfig config, EpisodeOptions options)
    : options_(options), sim_((options.validate(), std::move(config))) {}

Episode EpisodeGenerator::generate(EventClass label, uint64_t seed) {
  const auto& set = objects(options_.objects);
  Rng rng(seed * 0xA24BAED4963EE407ull + static_cast<uint64_t>(label) * 0x9E3779B97F4A7C15ull + 1);
  const auto& o = set[std::uniform_int_distribution<size_t>(0, set.size() - 1)(rng)];
  return generate(label, o, seed);
}

Episode EpisodeGenerator::generate(EventClass label, const ObjectProps& object, uint64_t seed) {
  Episode ep;
  ep.label = label;
  ep.seed = seed;
  ep.script = make_script(label, object, options_, seed);
  ep.window_begin = options_.window_begin();
  sim_.reset(seed);
  sim_.set_object(ep.script.object);
  const double dt = 1.0 / options_.fps;
  ep.truth.reserve(ep.script.states.size());
  for (size_t i = 0; i < ep.script.states.size(); ++i) {
    ContactState s = ep.script.states[i];
    s.sensor = sim_.sensor().name;
    Frame f = sim_.step(s, dt, ep.script.cues[i]);
    ep.images.push_back(std::move(f.image));
    ep.truth.push_back(std::move(f.truth));
  }
  return ep;
}

}  // namespace tactile::sim
