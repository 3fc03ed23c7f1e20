#pragma once
// The displacement service: tactile/<sensor>/image_raw (sensor_msgs/Image) -> marker tracking ->
// tactile/<sensor>/displacement (tactile_msgs/DisplacementField, every frame with a reference), a lower-rate
// HSV picture of the field on tactile/<sensor>/displacement/hsv (sensor_msgs/Image bgr8), re-reference on
// the "command" topic (verb "rereference", target "displacement" or empty, sensor or empty), and
// Diagnostics per sensor (rates, latency image stamp -> field, marker counts, tracking status; STALE when
// the camera stops). One process serves several sensors. The algorithms are tactile::tracking's.
#include <atomic>
#include <chrono>
#include <map>
#include <optional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tactile/dds/diagnostics.hpp"
#include "tactile/dds/participant.hpp"
#include "tactile/tracking/pipeline.hpp"

namespace tactile::services {

struct DisplacementConfig {
  std::vector<std::string> sensors{"left"};
  std::string input_leaf = "image_raw";
  std::string output_leaf = "displacement";
  std::string hsv_leaf = "displacement/hsv";
  /// HSV pictures per second per sensor (0: none).
  double hsv_rate_hz = 5.0;
  /// Magnitude shown at full value in the HSV picture, px (0: per picture).
  float hsv_max_px = 0.f;
  /// Size of the HSV picture.
  int hsv_width = 300;
  int hsv_height = 300;
  /// Diagnostics STALE after this long without an image, s.
  double stale_after_s = 1.0;
  std::chrono::milliseconds diagnostics_period{1000};
  tracking::PipelineOptions pipeline;
  /// The sensor profile of every sensor (pipeline.profile for all), and of single sensors by name (these win).
  std::optional<tracking::SensorProfile> profile;
  std::map<std::string, tracking::SensorProfile> sensor_profiles;
  /// The pipeline options of one sensor: `pipeline` with its profile.
  tracking::PipelineOptions pipeline_for(const std::string& sensor) const;
  /// Throws InvalidInput naming the bad value.
  void validate() const;
};

/// Counters of one sensor (also in its Diagnostics).
struct SensorCounters {
  uint64_t frames = 0;     // images processed
  uint64_t fields = 0;     // fields published
  uint64_t bad_input = 0;  // unusable images
  uint64_t covered = 0;
  uint64_t jumps = 0;
  uint64_t implausible = 0;  // frames whose field was physically absurd (not published)
  uint64_t rereferences = 0;
  /// The reference's quality (markers held, per mille of the gel area covered, whether it is poor).
  uint32_t reference_markers = 0, reference_coverage_permille = 0;
  bool reference_poor = false;
  uint32_t tracked = 0, filled = 0, expected = 0;  // last frame
  tracking::TrackingStatus status = tracking::TrackingStatus::NoReference;
};

class DisplacementService {
 public:
  DisplacementService(dds::Participant& participant, DisplacementConfig config);
  ~DisplacementService();
  DisplacementService(const DisplacementService&) = delete;
  DisplacementService& operator=(const DisplacementService&) = delete;

  const DisplacementConfig& config() const { return config_; }
  SensorCounters counters(const std::string& sensor) const;
  /// Same as a "rereference" command (empty sensor: all).
  void request_reference(const std::string& sensor = {});

 private:
  struct Sensor;
  void watchdog();
  void process_image(Sensor& sensor, const sensor_msgs::msg::Image& m, const cv::Mat& img, const std::string& bad,
                     dds::Level& level, std::string& status);
  DisplacementConfig config_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  struct CommandSub;
  std::unique_ptr<CommandSub> command_;
  std::atomic<bool> stop_{false};
  std::thread watchdog_;
};

}  // namespace tactile::services
