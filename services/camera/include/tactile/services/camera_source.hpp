#pragma once
// Frame sources of the camera service, free of DDS: the FingerVision simulator (scripted episodes or live,
// driven by a contact state), a V4L2 device, a video file and an image folder. A source spec is text
// (command line) or YAML (config file):
//
//   sim[:CLASSES][,key=value...]      scripted episodes; CLASSES = all (default) or class names/ids joined
//                                     by '+' (e.g. sim:rolling+stable); keys: order=cycle|random, seed=N,
//                                     objects=training|held_out|all, object=NAME, episodes=N (0 = endless),
//                                     preset=clean|typical|worst, size=640x480|320x240, encoding=bgr8|mono8
//   sim-live[,key=value...]           live simulator driven by set_contact(); keys: seed, preset, size, encoding
//   v4l2:/dev/videoN[,key=value...]   a camera; keys: width, height, fps, fourcc=MJPG|YUYV, encoding
//   video:PATH[,key=value...]         .mp4/.m4v/.avi; keys: loop=0|1, fps (override), encoding, size
//   images:FOLDER[,key=value...]      sorted *.png/*.jpg/*.jpeg; keys: loop=0|1, fps, encoding, size
//   /dev/videoN, PATH.mp4, FOLDER     the kind is guessed from the path
//
// Every key may also be given as a default for all sensors (SourceDefaults, from the command line).
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tactile/core/events.hpp"
#include "tactile/core/time.hpp"
#include "tactile/sim/contact.hpp"

namespace tactile::camera {

enum class SourceKind : uint8_t { Sim, SimLive, V4l2, Video, Images };
/// "sim", "sim-live", "v4l2", "video", "images".
const char* kind_name(SourceKind k);

enum class PixelFormat : uint8_t { Native, Bgr8, Mono8 };

/// A parsed source description. Empty optionals: the defaults (SourceDefaults, then the source's own).
struct SourceSpec {
  SourceKind kind = SourceKind::Sim;
  /// Device, file or folder path (v4l2/video/images).
  std::string path;
  /// sim: the classes of the episodes, in order (empty: all 7).
  std::vector<EventClass> classes;
  bool random_order = false;
  std::optional<uint64_t> seed;
  std::string object_set = "training";
  /// sim: one catalogue object for every episode (empty: a random object per episode).
  std::string object;
  /// sim: number of episodes before the source ends (0: endless).
  int episodes = 0;
  std::string preset = "typical";
  std::optional<int> width;
  std::optional<int> height;
  std::optional<double> fps;
  std::optional<PixelFormat> format;
  std::optional<bool> loop;
  std::string fourcc;
  /// profile=NAME|PATH: the sensor profile (tactile calibrate) whose camera block gives the size and frame rate
  /// where the source does not (its displacement service takes the same profile: --sensor-profile).
  std::string profile;
  /// Where the spec came from ("--sensor left=..." or "config.yaml: sensors.left"), for messages.
  std::string origin;
};

/// Defaults that apply to every sensor unless its spec says otherwise.
struct SourceDefaults {
  double fps = 30.0;
  int width = 640;
  int height = 480;
  PixelFormat format = PixelFormat::Native;  // sim: bgr8
  bool loop = false;                         // files and folders; sim episodes are endless unless episodes=N
  uint64_t seed = 1;
};

/// Parses "sim:rolling,seed=3", "video:/x.mp4,loop=1", "/dev/video0", ... Throws InvalidInput naming the
/// bad part and origin.
SourceSpec parse_source(const std::string& text, const std::string& origin = "source");

/// One sensor served by the camera service.
struct SensorSpec {
  std::string name;
  SourceSpec source;
};
/// Parses "left=sim" (the --sensor option). Throws InvalidInput.
SensorSpec parse_sensor(const std::string& text, const std::string& origin = "--sensor");

/// A camera configuration file:
///   rate: 30                   # defaults for every sensor (keys of SourceDefaults: rate, width, height,
///   encoding: bgr8             #   encoding, loop, seed)
///   sensors:
///     left: sim:rolling+stable           # a source string ...
///     right:                              # ... or a map: source (string) plus any source keys
///       source: video:/data/right.mp4
///       loop: true
struct CameraConfig {
  SourceDefaults defaults;
  std::vector<SensorSpec> sensors;
  /// Which defaults were given in the file (so the command line can still override the others).
  std::map<std::string, std::string> given;
  /// as_fast_as_consumed: true|false in the file.
  std::optional<bool> as_fast_as_consumed;
};
/// Parses a YAML text; origin names the file in messages. Throws InvalidInput.
CameraConfig parse_config(const std::string& yaml, const std::string& origin);
/// Reads and parses a file. Throws IoError if unreadable, InvalidInput if invalid.
CameraConfig load_config(const std::string& path);

/// "640x480" -> (640, 480). Throws InvalidInput naming origin.
std::pair<int, int> parse_size(const std::string& text, const std::string& origin);
/// "bgr8", "mono8", "native". Throws InvalidInput naming origin.
PixelFormat parse_format(const std::string& text, const std::string& origin);

/// A frame as it left the source.
struct CapturedFrame {
  cv::Mat image;   ///< CV_8UC3 (BGR) or CV_8UC1
  Stamp stamp;     ///< capture time (set by the source for devices; by the pacer for generated frames)
  uint64_t index = 0;
  /// sim: the class of the episode and the frame's place in it (for tests and the label tool).
  int event_class = -1;
  bool in_window = false;
};

enum class ReadStatus : uint8_t {
  Frame,     ///< a frame was produced
  Again,     ///< nothing this time (device timeout, no frame yet); try again
  Failed,    ///< the device/file failed (message in error()); the source tries to reopen on the next read
  Finished,  ///< end of a file/folder without loop, or the configured episodes are done
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Produces the next frame. Never throws for a device or file that fails at run time (ReadStatus::Failed).
  virtual ReadStatus read(CapturedFrame& out) = 0;
  /// True if the source delivers at its own pace (a camera: read() blocks until the next frame and stamps
  /// it); false if the caller paces it (simulator, files).
  virtual bool self_paced() const { return false; }
  /// Frames per second the source is meant to deliver.
  virtual double rate_hz() const = 0;
  /// Image size and encoding it produces ("bgr8" or "mono8").
  virtual cv::Size size() const = 0;
  virtual std::string encoding() const = 0;
  virtual std::string describe() const = 0;
  /// The last run-time error (Failed), empty if none.
  virtual std::string error() const { return {}; }
  /// Live simulator only: the contact to render from now on (ignored by other sources).
  virtual void set_contact(const sim::ContactState&) {}
  virtual bool live() const { return false; }
};

/// Opens the source. Throws IoError naming the device/file if it cannot be opened or read at all, and
/// InvalidInput for a bad spec (both name spec.origin).
std::unique_ptr<FrameSource> open_source(const SourceSpec& spec, const SourceDefaults& defaults = {});

/// Image files of a folder in name order (png/jpg/jpeg, case-insensitive). Throws IoError if the folder
/// cannot be read or holds none.
std::vector<std::string> list_images(const std::string& folder);

}  // namespace tactile::camera
