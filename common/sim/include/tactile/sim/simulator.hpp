#pragma once
// The FingerVision camera simulator: contact mechanics -> marker positions -> a camera image of dark
// markers on a clear gel in front of a moving, cluttered scene, with ground truth per frame.
//
// Ground-truth field DEFINITION (the whole team uses it): cell (r, c) of a field holds the displacement
// in pixels of the gel point whose REFERENCE (rest) position is grid point (r, c) (Lagrangian), the grid
// spanning SensorModel::grid() (tactile::sim::default_grid).
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "tactile/core/field.hpp"
#include "tactile/sim/contact.hpp"
#include "tactile/sim/sensor.hpp"

namespace tactile::sim {

enum class Encoding : uint8_t { Bgr8, Mono8 };

/// How the camera image looks. Presets: clean() (flat scene, no noise: for debugging), typical() (the
/// default: what the real sensor looks like), worst() (everything at its worst, for robustness tests).
struct RenderOptions {
  Encoding encoding = Encoding::Bgr8;
  /// Cluttered textured scene behind the gel; false: flat grey.
  bool cluttered_background = true;
  /// Typical speed of the scene behind the gel, px/frame at 640x480 (scaled for other sizes).
  double background_speed_px = 0.6;
  /// Object in contact seen through the gel; fingers holding it (probability per episode).
  bool show_object = true;
  double finger_probability = 0.5;
  /// Amplitude of global brightness changes (relative) over an episode.
  double brightness_variation = 0.12;
  /// Optical blur of markers and scene (sigma, px at 640x480).
  double blur_sigma_px = 0.9;
  /// Relative darkening in the corners (0: none).
  double vignetting = 0.35;
  /// Radial lens distortion k1 on coordinates normalised by the half-diagonal (0: off; -0.15 wide-angle).
  double lens_k1 = 0.0;
  /// Sensor noise, grey levels (standard deviation).
  double noise_sigma = 2.5;
  /// Probability per episode that a glare (a bright reflection) covers some markers.
  double glare_probability = 0.08;
  /// Probability per marker and episode that it is missing (worn off) for the whole episode.
  double missing_marker_rate = 0.004;
  /// Probability per episode of a short occlusion (a dark shadow passing over part of the gel).
  double shadow_probability = 0.1;

  static RenderOptions clean();
  static RenderOptions typical();
  static RenderOptions worst();
  /// clean(), typical() or worst() by name; throws InvalidInput naming any other name.
  static RenderOptions preset(std::string_view name);
  void validate() const;
};

/// Marker position noise: the gel's own jitter, fitted so that the fields a tracker measures on rendered noncontact
/// frames (render -> track -> interpolate, which adds the tracker's localisation and reference noise) match the real
/// sensor's noise floor (fv_raspi: mean |d| 0.07-0.10 px in noncontact, per-frame max 0.4-1.0 px, at 640x480; scaled
/// by image width for other sizes). The ground-truth fields (a perfect tracker) are therefore quieter than that.
struct NoiseModel {
  /// Per-marker jitter, px (standard deviation per axis, at 640x480), AR(1) over frames.
  double jitter_px = 0.03;
  double jitter_correlation = 0.6;
  /// Probability per marker and frame of a one-frame outlier of spike_px.
  double spike_rate = 0.008;
  double spike_px = 0.9;

  static NoiseModel real_sensor() { return {}; }
  static NoiseModel none() { return {0.0, 0.0, 0.0, 0.0}; }
  void validate() const;
};

struct SimConfig {
  SensorModel sensor = SensorModel::fv640();
  RenderOptions render = RenderOptions::typical();
  NoiseModel noise = NoiseModel::real_sensor();
  GelParams gel;
  uint64_t seed = 1;
  /// false: ground truth only (no image), much faster.
  bool render_images = true;
  void validate() const;
};

/// Per-frame ground truth.
struct FrameTruth {
  int index = 0;
  double time_s = 0.0;
  ContactState state;
  /// Marker rest positions and current positions as drawn (physics + jitter), px; visible = drawn with
  /// enough contrast to be seen (not missing, not under glare or shadow, inside the image, and at least
  /// half of the dot over a scene brighter than its ink: see marker_seen_fraction).
  std::vector<cv::Point2f> marker_ref_px;
  std::vector<cv::Point2f> marker_px;
  std::vector<uint8_t> marker_visible;
  /// Per marker, computed from the rendered scene behind the dot (the image is not affected; empty when
  /// images are not rendered): marker_contrast = how much the ink darkens the scene behind it, grey levels of the
  /// final image before noise, averaged over the dot's footprint (weighted by its ink);
  /// marker_seen_fraction = the ink-weighted fraction of the footprint where that darkening is at least
  /// 18 grey levels (the rest is over a scene as dark as the ink: nothing of the dot shows there);
  /// marker_surround_dark = fraction of the pixels just around the dot (to about radius + 3 blur sigma)
  /// whose scene is that dark too (clutter touching the dot). A marker is visible only if
  /// marker_seen_fraction >= 0.5 (and not missing, glared, shadowed or outside the image).
  std::vector<float> marker_contrast;
  std::vector<float> marker_seen_fraction;
  std::vector<float> marker_surround_dark;
  /// 30x30 field (see the definition above) including the sensor noise a perfect tracker would see
  /// (the marker jitter, interpolated), and the noise-free physics field.
  Field field;
  Field field_clean;
};

struct Frame {
  cv::Mat image;  // CV_8UC3 (bgr8) or CV_8UC1 (mono8); empty if render_images is false
  FrameTruth truth;
};

/// Hints for the scene beyond the contact (scripted episodes use them; live mode guesses).
struct SceneCue {
  /// Distance of the object from the gel when not in contact, mm (< 0: automatic: it recedes after a
  /// release and is absent otherwise).
  double object_distance_mm = -1.0;
};

class Simulator {
 public:
  /// Throws InvalidInput on a bad config.
  explicit Simulator(SimConfig config);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  /// A new scene (background, lighting, glare, missing markers, fingers) from seed; time back to 0, gel
  /// at rest. The object is kept.
  void reset(uint64_t seed);
  void set_object(const ObjectProps& object);
  const ObjectProps& object() const;

  /// Live mode: advances by dt seconds (> 0) to the given contact state and returns the new frame.
  /// If state.object_name names another object than the current one, that object is looked up in the
  /// catalogue (or made from the state's shape, hardness and friction). Throws InvalidInput on an
  /// invalid state or dt.
  Frame step(const ContactState& state, double dt = 1.0 / 30.0, const SceneCue& cue = {});

  const SimConfig& config() const;
  const SensorModel& sensor() const;
  int frame_index() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactile::sim
