#pragma once
// The camera sensor service: for each configured sensor, publishes sensor_msgs/Image on
// tactile/<sensor>/image_raw (QoS preset sensor; header.stamp = capture time, frame_id = <sensor>_optical)
// from its FrameSource, and tactile_msgs/Diagnostics (process "camera", the sensor's name) with the frame rate
// and the dropped, late and failed frame counters. A live simulator source subscribes to
// tactile/<sensor>/contact_state (tactile_msgs/ContactState); until a message arrives the gel shows no contact.
//
// Health per sensor: OK while frames flow; STALE when none came for stale_after (a camera that stopped
// delivering), ERROR while the source fails (device gone; it is reopened); back to OK when frames return.
//
// as_fast_as_consumed: the image writer is reliable keep-last-1; after each frame the service waits until
// every matched reliable reader acknowledged it (DataWriter::wait_for_acknowledgments) before reading the
// next one, and it publishes nothing until a reader matched. Best-effort readers are not waited for.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "tactile/dds/participant.hpp"
#include "tactile/services/camera_runner.hpp"
#include "tactile/services/camera_source.hpp"

namespace tactile::camera {

struct ServiceOptions {
  bool as_fast_as_consumed = false;
  /// Frame rate override for every sensor (<= 0: each source's rate).
  double rate_hz = 0.0;
  /// No frame for this long (or 5 periods, whichever is longer) -> STALE.
  std::chrono::milliseconds stale_after{1000};
  std::chrono::milliseconds diagnostics_period{1000};
  /// Longest wait for acknowledgements of one frame in as_fast_as_consumed mode.
  std::chrono::milliseconds ack_timeout{1000};
};

/// A sensor to serve: a name and its opened source.
struct SensorSource {
  std::string name;
  std::unique_ptr<FrameSource> source;
};

class CameraService {
 public:
  /// Creates the writers, subscriptions and diagnostics; throws InvalidInput for a bad or duplicate sensor
  /// name, DdsError if DDS refuses. Frames flow after start().
  CameraService(dds::Participant& participant, std::vector<SensorSource> sensors, ServiceOptions options = {});
  ~CameraService();
  CameraService(const CameraService&) = delete;
  CameraService& operator=(const CameraService&) = delete;

  void start();
  void stop();
  /// True when every source has finished (end of files without loop, episodes done).
  bool finished() const;
  /// Blocks until finished() or shutdown is requested (tactile/core/shutdown.hpp).
  void run();

  struct SensorStatus {
    std::string name;
    std::string source;
    RunnerStats stats;
    int level = 0;  ///< tactile::dds::Level
    std::string message;
    int matched = 0;
  };
  std::vector<SensorStatus> status() const;

 private:
  struct Sensor;
  void monitor();
  dds::Participant& participant_;
  ServiceOptions options_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::atomic<bool> stop_{false};
  std::thread monitor_;
};

/// Opens the sources of a configuration: an IoError/InvalidInput names the sensor and its source.
std::vector<SensorSource> open_sensors(const std::vector<SensorSpec>& specs, const SourceDefaults& defaults);

}  // namespace tactile::camera
