#include "tactile/services/camera_source.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/core/log.hpp"
#include "tactile/dds/naming.hpp"
#include "tactile/sim/episode.hpp"
#include "tactile/sim/objects.hpp"
#include "tactile/sim/simulator.hpp"
#include "tactile/tracking/profile.hpp"

namespace fs = std::filesystem;

namespace tactile::camera {

const char* kind_name(SourceKind k) {
  switch (k) {
    case SourceKind::Sim: return "sim";
    case SourceKind::SimLive: return "sim-live";
    case SourceKind::V4l2: return "v4l2";
    case SourceKind::Video: return "video";
    case SourceKind::Images: return "images";
  }
  return "?";
}

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

bool has_video_extension(const std::string& path) {
  const auto ext = lower(fs::path(path).extension().string());
  return ext == ".mp4" || ext == ".m4v" || ext == ".avi" || ext == ".mkv" || ext == ".mov";
}

bool has_image_extension(const fs::path& p) {
  const auto ext = lower(p.extension().string());
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

long long parse_int(const std::string& v, const std::string& what) {
  try {
    size_t n = 0;
    const long long x = std::stoll(v, &n);
    if (n == v.size()) return x;
  } catch (const std::exception&) {
  }
  throw InvalidInput(what + ": '" + v + "' is not an integer");
}

double parse_double(const std::string& v, const std::string& what) {
  try {
    size_t n = 0;
    const double x = std::stod(v, &n);
    if (n == v.size() && std::isfinite(x)) return x;
  } catch (const std::exception&) {
  }
  throw InvalidInput(what + ": '" + v + "' is not a number");
}

bool parse_bool(const std::string& v, const std::string& what) {
  const auto l = lower(v);
  if (l == "1" || l == "true" || l == "yes" || l == "on") return true;
  if (l == "0" || l == "false" || l == "no" || l == "off") return false;
  throw InvalidInput(what + ": '" + v + "' is not a boolean (true/false, 1/0)");
}

std::vector<EventClass> parse_classes(const std::string& text, const std::string& what) {
  std::vector<EventClass> out;
  if (text.empty() || text == "all") return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, '+')) {
    item = trim(item);
    const auto named = classes_named(item);
    if (named.empty())
      throw InvalidInput(what + ": '" + item + "' is not a contact event class (" + class_word_choices() + ")");
    out.insert(out.end(), named.begin(), named.end());
  }
  return out;
}

const std::set<std::string>& keys_of(SourceKind k) {
  static const std::set<std::string> sim{"order", "seed", "objects", "object", "episodes", "preset", "size",
                                         "encoding", "fps", "class", "classes", "profile"};
  static const std::set<std::string> live{"seed", "preset", "size", "encoding", "fps", "profile"};
  static const std::set<std::string> v4l2{"width", "height", "fps", "fourcc", "encoding", "size", "profile"};
  static const std::set<std::string> file{"loop", "fps", "encoding", "size", "profile"};
  switch (k) {
    case SourceKind::Sim: return sim;
    case SourceKind::SimLive: return live;
    case SourceKind::V4l2: return v4l2;
    default: return file;
  }
}

void apply_key(SourceSpec& s, const std::string& key, const std::string& value, const std::string& where) {
  const auto& allowed = keys_of(s.kind);
  if (!allowed.count(key)) {
    std::string list;
    for (const auto& k : allowed) list += " " + k;
    throw InvalidInput(where + ": unknown key '" + key + "' for a " + kind_name(s.kind) + " source (known:" + list +
                       ")");
  }
  const std::string what = where + ": " + key;
  if (key == "class" || key == "classes") {
    s.classes = parse_classes(value, what);
  } else if (key == "order") {
    if (value == "random") s.random_order = true;
    else if (value == "cycle") s.random_order = false;
    else throw InvalidInput(what + ": '" + value + "' is not cycle or random");
  } else if (key == "seed") {
    const auto v = parse_int(value, what);
    if (v < 0) throw InvalidInput(what + ": '" + value + "' must not be negative");
    s.seed = static_cast<uint64_t>(v);
  } else if (key == "objects") {
    sim::parse_object_set(value);  // validates
    s.object_set = value;
  } else if (key == "object") {
    if (!sim::find_object(value)) {
      throw InvalidInput(what + ": '" + value + "' is not an object of the catalogue (see tactile sim objects)");
    }
    s.object = value;
  } else if (key == "episodes") {
    const auto v = parse_int(value, what);
    if (v < 0 || v > 1000000000) throw InvalidInput(what + ": '" + value + "' must be 0 (endless) or a positive count");
    s.episodes = static_cast<int>(v);
  } else if (key == "preset") {
    if (value != "clean" && value != "typical" && value != "worst") {
      throw InvalidInput(what + ": '" + value + "' is not clean, typical or worst");
    }
    s.preset = value;
  } else if (key == "size") {
    const auto [w, h] = parse_size(value, what);
    s.width = w;
    s.height = h;
  } else if (key == "width" || key == "height") {
    const auto v = parse_int(value, what);
    if (v < 16 || v > 8192) throw InvalidInput(what + ": '" + value + "' is not a size in pixels (16..8192)");
    (key == "width" ? s.width : s.height) = static_cast<int>(v);
  } else if (key == "fps") {
    const double v = parse_double(value, what);
    if (v <= 0 || v > 1000) throw InvalidInput(what + ": '" + value + "' must be in (0, 1000] frames per second");
    s.fps = v;
  } else if (key == "encoding") {
    s.format = parse_format(value, what);
  } else if (key == "loop") {
    s.loop = parse_bool(value, what);
  } else if (key == "profile") {
    if (value.empty()) throw InvalidInput(what + ": empty (a profile name or YAML path, see tactile calibrate)");
    s.profile = value;  // read once all keys are known (finish_spec)
  } else if (key == "fourcc") {
    if (value.size() != 4) throw InvalidInput(what + ": '" + value + "' is not a four-character code (MJPG, YUYV)");
    s.fourcc = value;
  }
}

// The camera block of the source's profile, where the source gives no size or rate of its own.
void apply_profile(SourceSpec& s) {
  if (s.profile.empty()) return;
  tracking::SensorProfile p;
  try {
    p = tracking::load_profile(s.profile);
  } catch (const Error& e) {
    throw InvalidInput(s.origin + ": profile: " + e.what());
  }
  if (!s.width && !s.height && p.model.image_size.width > 0) {
    s.width = p.model.image_size.width;
    s.height = p.model.image_size.height;
  }
  if (!s.fps && p.fps > 0) s.fps = p.fps;
}

// After all keys: the profile's camera block, then the simulator's sizes checked.
void finish_spec(SourceSpec& s) {
  apply_profile(s);
  if (s.kind != SourceKind::Sim && s.kind != SourceKind::SimLive) return;
  if (!s.width) return;
  if (!((*s.width == 640 && *s.height == 480) || (*s.width == 320 && *s.height == 240))) {
    throw InvalidInput(s.origin + ": the simulator renders 640x480 or 320x240, not " + std::to_string(*s.width) + "x" +
                       std::to_string(*s.height));
  }
}

}  // namespace

std::pair<int, int> parse_size(const std::string& text, const std::string& origin) {
  const auto x = lower(text).find('x');
  if (x != std::string::npos) {
    try {
      size_t n1 = 0, n2 = 0;
      const int w = std::stoi(text.substr(0, x), &n1);
      const int h = std::stoi(text.substr(x + 1), &n2);
      if (n1 == x && n2 == text.size() - x - 1 && w >= 16 && h >= 16 && w <= 8192 && h <= 8192) return {w, h};
    } catch (const std::exception&) {
    }
  }
  throw InvalidInput(origin + ": '" + text + "' is not an image size WIDTHxHEIGHT (e.g. 640x480)");
}

PixelFormat parse_format(const std::string& text, const std::string& origin) {
  if (text == "bgr8") return PixelFormat::Bgr8;
  if (text == "mono8") return PixelFormat::Mono8;
  if (text == "native") return PixelFormat::Native;
  throw InvalidInput(origin + ": '" + text + "' is not an encoding (bgr8, mono8 or native)");
}

SourceSpec parse_source(const std::string& text_in, const std::string& origin) {
  const std::string text = trim(text_in);
  SourceSpec s;
  s.origin = origin;
  if (text.empty()) throw InvalidInput(origin + ": empty source (sim, sim-live, v4l2:/dev/videoN, video:FILE, images:DIR)");
  // head[,k=v,...]: keys are recognised from the first ",name=" so paths may still hold commas elsewhere.
  std::string head = text, rest;
  for (size_t pos = text.find(','); pos != std::string::npos; pos = text.find(',', pos + 1)) {
    const auto eq = text.find('=', pos);
    const auto next = text.find(',', pos + 1);
    if (eq != std::string::npos && (next == std::string::npos || eq < next)) {
      head = text.substr(0, pos);
      rest = text.substr(pos + 1);
      break;
    }
  }
  auto take_prefix = [&](const std::string& prefix) {
    if (head.rfind(prefix, 0) == 0) {
      s.path = head.substr(prefix.size());
      return true;
    }
    return false;
  };
  if (head == "sim-live" || head == "sim_live") {
    s.kind = SourceKind::SimLive;
  } else if (head == "sim" || take_prefix("sim:")) {
    s.kind = SourceKind::Sim;
    s.classes = parse_classes(s.path, origin + ": sim classes");
    s.path.clear();
  } else if (take_prefix("v4l2:")) {
    s.kind = SourceKind::V4l2;
  } else if (take_prefix("video:") || take_prefix("file:")) {
    s.kind = SourceKind::Video;
  } else if (take_prefix("images:") || take_prefix("folder:")) {
    s.kind = SourceKind::Images;
  } else if (head.rfind("/dev/video", 0) == 0) {
    s.kind = SourceKind::V4l2;
    s.path = head;
  } else if (has_video_extension(head)) {
    s.kind = SourceKind::Video;
    s.path = head;
  } else if (std::error_code ec; fs::is_directory(head, ec)) {
    s.kind = SourceKind::Images;
    s.path = head;
  } else {
    throw InvalidInput(origin + ": cannot tell what source '" + head +
                       "' is: use sim, sim-live, v4l2:/dev/videoN, video:FILE (.mp4/.m4v/.avi) or images:FOLDER");
  }
  if ((s.kind == SourceKind::V4l2 || s.kind == SourceKind::Video || s.kind == SourceKind::Images) && s.path.empty()) {
    throw InvalidInput(origin + ": a " + std::string(kind_name(s.kind)) + " source needs a path, e.g. " +
                       (s.kind == SourceKind::V4l2 ? "v4l2:/dev/video0" : s.kind == SourceKind::Video ? "video:/data/x.mp4" : "images:/data/frames"));
  }
  std::stringstream ss(rest);
  std::string item;
  while (!rest.empty() && std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw InvalidInput(origin + ": '" + item + "' in '" + text + "' is not key=value");
    }
    apply_key(s, trim(item.substr(0, eq)), trim(item.substr(eq + 1)), origin);
  }
  finish_spec(s);
  return s;
}

SensorSpec parse_sensor(const std::string& text, const std::string& origin) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    throw InvalidInput(origin + " '" + text + "': expected NAME=SOURCE, e.g. left=sim or right=video:/data/x.mp4");
  }
  SensorSpec s;
  s.name = trim(text.substr(0, eq));
  try {
    dds::check_sensor_name(s.name);
  } catch (const InvalidInput& e) {
    throw InvalidInput(origin + " '" + text + "': " + e.what());
  }
  s.source = parse_source(text.substr(eq + 1), origin + " " + s.name);
  return s;
}

namespace {

std::string scalar(const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar()) throw InvalidInput(where + ": expected a single value");
  return n.as<std::string>();
}

}  // namespace

CameraConfig parse_config(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(origin + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw InvalidInput(origin + ": expected a map with 'sensors:' (and optional defaults)");
  CameraConfig c;
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    const std::string where = origin + ": " + key;
    if (key == "sensors") continue;
    const auto v = scalar(kv.second, where);
    c.given[key] = v;
    if (key == "rate" || key == "fps") {
      c.defaults.fps = parse_double(v, where);
      if (c.defaults.fps <= 0 || c.defaults.fps > 1000) throw InvalidInput(where + ": '" + v + "' must be in (0, 1000]");
    } else if (key == "size") {
      std::tie(c.defaults.width, c.defaults.height) = parse_size(v, where);
    } else if (key == "width") {
      c.defaults.width = static_cast<int>(parse_int(v, where));
    } else if (key == "height") {
      c.defaults.height = static_cast<int>(parse_int(v, where));
    } else if (key == "encoding") {
      c.defaults.format = parse_format(v, where);
    } else if (key == "loop") {
      c.defaults.loop = parse_bool(v, where);
    } else if (key == "seed") {
      c.defaults.seed = static_cast<uint64_t>(parse_int(v, where));
    } else if (key == "as_fast_as_consumed") {
      c.as_fast_as_consumed = parse_bool(v, where);
    } else {
      throw InvalidInput(where + ": unknown key (known: sensors, rate, size, width, height, encoding, loop, seed, "
                         "as_fast_as_consumed)");
    }
  }
  const auto sensors = root["sensors"];
  if (!sensors || !sensors.IsMap() || sensors.size() == 0) {
    throw InvalidInput(origin + ": 'sensors' must map sensor names to sources (e.g. sensors: {left: sim})");
  }
  std::set<std::string> seen;
  for (const auto& kv : sensors) {
    SensorSpec s;
    s.name = kv.first.as<std::string>();
    const std::string where = origin + ": sensors." + s.name;
    try {
      dds::check_sensor_name(s.name);
    } catch (const InvalidInput& e) {
      throw InvalidInput(where + ": " + e.what());
    }
    if (!seen.insert(s.name).second) throw InvalidInput(where + ": sensor given twice");
    if (kv.second.IsScalar()) {
      s.source = parse_source(kv.second.as<std::string>(), where);
    } else if (kv.second.IsMap()) {
      if (!kv.second["source"]) throw InvalidInput(where + ": a sensor map needs 'source:'");
      s.source = parse_source(scalar(kv.second["source"], where + ".source"), where);
      for (const auto& opt : kv.second) {
        const auto k = opt.first.as<std::string>();
        if (k == "source") continue;
        if (k == "path") {
          s.source.path = scalar(opt.second, where + ".path");
          continue;
        }
        apply_key(s.source, k, scalar(opt.second, where + "." + k), where);
      }
      finish_spec(s.source);
    } else {
      throw InvalidInput(where + ": expected a source string or a map with 'source:'");
    }
    c.sensors.push_back(std::move(s));
  }
  return c;
}

CameraConfig load_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read the camera configuration '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path);
}

std::vector<std::string> list_images(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw IoError("image folder '" + folder + "' does not exist or is not a folder");
  std::vector<std::string> files;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file() && has_image_extension(it->path())) files.push_back(it->path().string());
  }
  if (ec) throw IoError("cannot read image folder '" + folder + "': " + ec.message());
  if (files.empty()) throw IoError("image folder '" + folder + "' holds no .png/.jpg/.jpeg files");
  std::sort(files.begin(), files.end());
  return files;
}

// ---------------------------------------------------------------------------------------------------------
// Sources

namespace {

/// Converts to the requested encoding and size (files and devices; the simulator renders directly).
cv::Mat conform(const cv::Mat& in, PixelFormat fmt, cv::Size size) {
  cv::Mat img = in;
  if (img.depth() != CV_8U) {
    cv::Mat tmp;
    img.convertTo(tmp, CV_8U, img.depth() == CV_16U ? 1.0 / 256 : 1.0);
    img = tmp;
  }
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  if (fmt == PixelFormat::Mono8 && img.channels() == 3) {
    cv::Mat g;
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
    img = g;
  } else if (fmt == PixelFormat::Bgr8 && img.channels() == 1) {
    cv::Mat c;
    cv::cvtColor(img, c, cv::COLOR_GRAY2BGR);
    img = c;
  }
  if (size.width > 0 && img.size() != size) {
    cv::Mat r;
    cv::resize(img, r, size, 0, 0, cv::INTER_AREA);
    img = r;
  }
  return img;
}

std::string encoding_of(PixelFormat fmt, int channels) {
  if (fmt == PixelFormat::Mono8) return "mono8";
  if (fmt == PixelFormat::Bgr8) return "bgr8";
  return channels == 1 ? "mono8" : "bgr8";
}

sim::SimConfig sim_config(const SourceSpec& s, const SourceDefaults& d) {
  sim::SimConfig cfg;
  const int w = s.width.value_or(d.width), h = s.height.value_or(d.height);
  if (w == 320 && h == 240) cfg.sensor = sim::SensorModel::fv320();
  else if (w == 640 && h == 480) cfg.sensor = sim::SensorModel::fv640();
  else throw InvalidInput(s.origin + ": the simulator renders 640x480 or 320x240, not " + std::to_string(w) + "x" + std::to_string(h));
  cfg.render = sim::RenderOptions::preset(s.preset);
  const auto fmt = s.format.value_or(d.format);
  cfg.render.encoding = fmt == PixelFormat::Mono8 ? sim::Encoding::Mono8 : sim::Encoding::Bgr8;
  cfg.seed = s.seed.value_or(d.seed);
  return cfg;
}

class SimSource : public FrameSource {
 public:
  SimSource(const SourceSpec& s, const SourceDefaults& d)
      : spec_(s), cfg_(sim_config(s, d)), sim_(cfg_), rng_(cfg_.seed * 0x9E3779B97F4A7C15ull + 7),
        fps_(s.fps.value_or(d.fps)) {
    classes_ = s.classes;
    if (classes_.empty()) {
      for (int c = 0; c < kNumEventClasses; ++c) classes_.push_back(static_cast<EventClass>(c));
    }
    options_.fps = fps_;
    options_.objects = sim::parse_object_set(s.object_set);
    options_.validate();
    if (!s.object.empty()) object_ = sim::find_object(s.object);
  }
  ReadStatus read(CapturedFrame& out) override {
    if (step_ >= script_.states.size()) {
      if (spec_.episodes > 0 && episode_ >= static_cast<uint64_t>(spec_.episodes)) return ReadStatus::Finished;
      next_episode();
    }
    sim::ContactState st = script_.states[step_];
    st.sensor = sim_.sensor().name;
    sim::Frame f = sim_.step(st, 1.0 / fps_, script_.cues[step_]);
    out.image = std::move(f.image);
    out.event_class = static_cast<int>(script_.label);
    out.in_window = static_cast<int>(step_) >= options_.window_begin();
    ++step_;
    return ReadStatus::Frame;
  }
  double rate_hz() const override { return fps_; }
  cv::Size size() const override { return {cfg_.sensor.width, cfg_.sensor.height}; }
  std::string encoding() const override { return cfg_.render.encoding == sim::Encoding::Mono8 ? "mono8" : "bgr8"; }
  std::string describe() const override {
    std::string cls;
    for (auto c : classes_) {
      if (!cls.empty()) cls += '+';
      cls.append(event_name(c));
    }
    return "sim " + cls + " (" + std::to_string(cfg_.sensor.width) + "x" + std::to_string(cfg_.sensor.height) + " " +
           encoding() + ", " + spec_.preset + ", seed " + std::to_string(cfg_.seed) + ")";
  }

 private:
  void next_episode() {
    const EventClass label = spec_.random_order
                                 ? classes_[std::uniform_int_distribution<size_t>(0, classes_.size() - 1)(rng_)]
                                 : classes_[episode_ % classes_.size()];
    const uint64_t seed = cfg_.seed * 1000003ull + episode_ + 1;
    sim::ObjectProps obj;
    if (object_) {
      obj = *object_;
    } else {
      const auto& set = sim::objects(options_.objects);
      obj = set[std::uniform_int_distribution<size_t>(0, set.size() - 1)(rng_)];
    }
    script_ = sim::make_script(label, obj, options_, seed);
    sim_.reset(seed);
    sim_.set_object(script_.object);
    step_ = 0;
    ++episode_;
  }
  SourceSpec spec_;
  sim::SimConfig cfg_;
  sim::Simulator sim_;
  std::mt19937_64 rng_;
  double fps_;
  std::vector<EventClass> classes_;
  sim::EpisodeOptions options_;
  std::optional<sim::ObjectProps> object_;
  sim::Script script_;
  size_t step_ = 0;
  uint64_t episode_ = 0;
};

class SimLiveSource : public FrameSource {
 public:
  SimLiveSource(const SourceSpec& s, const SourceDefaults& d)
      : spec_(s), cfg_(sim_config(s, d)), sim_(cfg_), fps_(s.fps.value_or(d.fps)) {
    state_.in_contact = false;
  }
  ReadStatus read(CapturedFrame& out) override {
    sim::ContactState st;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      st = state_;
    }
    st.sensor = sim_.sensor().name;
    sim::Frame f = sim_.step(st, 1.0 / fps_);
    out.image = std::move(f.image);
    out.event_class = st.event_class == 255 ? -1 : st.event_class;
    out.in_window = st.in_contact;
    return ReadStatus::Frame;
  }
  void set_contact(const sim::ContactState& s) override {
    s.validate();
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = s;
  }
  bool live() const override { return true; }
  double rate_hz() const override { return fps_; }
  cv::Size size() const override { return {cfg_.sensor.width, cfg_.sensor.height}; }
  std::string encoding() const override { return cfg_.render.encoding == sim::Encoding::Mono8 ? "mono8" : "bgr8"; }
  std::string describe() const override {
    return "sim-live (" + std::to_string(cfg_.sensor.width) + "x" + std::to_string(cfg_.sensor.height) + " " +
           encoding() + ", " + spec_.preset + ")";
  }

 private:
  SourceSpec spec_;
  sim::SimConfig cfg_;
  sim::Simulator sim_;
  double fps_;
  std::mutex mutex_;
  sim::ContactState state_;
};

class V4l2Source : public FrameSource {
 public:
  V4l2Source(const SourceSpec& s, const SourceDefaults& d) : spec_(s), defaults_(d) {
    std::error_code ec;
    if (!fs::exists(s.path, ec)) {
      throw IoError(s.origin + ": V4L2 device '" + s.path + "' does not exist (is the camera plugged in? ls /dev/video*)");
    }
    if (!open()) throw IoError(s.origin + ": cannot open V4L2 device '" + s.path + "': " + error_);
  }
  ReadStatus read(CapturedFrame& out) override {
    if (!cap_.isOpened() && !open()) return ReadStatus::Failed;
    if (!cap_.grab()) {
      error_ = "V4L2 device '" + spec_.path + "' delivered no frame";
      cap_.release();
      return ReadStatus::Failed;
    }
    out.stamp = now_stamp();  // right after the buffer was dequeued
    cv::Mat raw;
    if (!cap_.retrieve(raw) || raw.empty()) {
      error_ = "V4L2 device '" + spec_.path + "' gave an undecodable frame";
      return ReadStatus::Again;
    }
    out.image = conform(raw, spec_.format.value_or(defaults_.format), {});
    size_ = out.image.size();
    encoding_ = out.image.channels() == 1 ? "mono8" : "bgr8";
    error_.clear();
    return ReadStatus::Frame;
  }
  bool self_paced() const override { return true; }
  double rate_hz() const override { return fps_; }
  cv::Size size() const override { return size_; }
  std::string encoding() const override { return encoding_; }
  std::string describe() const override {
    return "v4l2 " + spec_.path + " (" + std::to_string(size_.width) + "x" + std::to_string(size_.height) + " @ " +
           std::to_string(fps_).substr(0, 5) + " Hz)";
  }
  std::string error() const override { return error_; }

 private:
  bool open() {
    cap_.release();
    if (!cap_.open(spec_.path, cv::CAP_V4L2)) {
      error_ = "OpenCV's V4L2 backend cannot open '" + spec_.path + "'";
      return false;
    }
    if (!spec_.fourcc.empty()) {
      cap_.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc(spec_.fourcc[0], spec_.fourcc[1], spec_.fourcc[2], spec_.fourcc[3]));
    }
    cap_.set(cv::CAP_PROP_FRAME_WIDTH, spec_.width.value_or(defaults_.width));
    cap_.set(cv::CAP_PROP_FRAME_HEIGHT, spec_.height.value_or(defaults_.height));
    cap_.set(cv::CAP_PROP_FPS, spec_.fps.value_or(defaults_.fps));
    size_ = {static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH)), static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT))};
    const double f = cap_.get(cv::CAP_PROP_FPS);
    fps_ = f > 0 && f < 1000 ? f : spec_.fps.value_or(defaults_.fps);
    const bool mono = spec_.format.value_or(defaults_.format) == PixelFormat::Mono8;
    encoding_ = mono ? "mono8" : "bgr8";
    return true;
  }
  SourceSpec spec_;
  SourceDefaults defaults_;
  cv::VideoCapture cap_;
  cv::Size size_;
  double fps_ = 30;
  std::string encoding_ = "bgr8";
  std::string error_;
};

class VideoSource : public FrameSource {
 public:
  VideoSource(const SourceSpec& s, const SourceDefaults& d) : spec_(s), loop_(s.loop.value_or(d.loop)) {
    std::error_code ec;
    if (!fs::is_regular_file(s.path, ec)) throw IoError(s.origin + ": video file '" + s.path + "' does not exist");
    std::ifstream probe(s.path);
    if (!probe) throw IoError(s.origin + ": video file '" + s.path + "' cannot be read (permissions?)");
    if (!cap_.open(s.path, cv::CAP_ANY) || !cap_.read(first_) || first_.empty()) {
      throw IoError(s.origin + ": '" + s.path + "' is not a readable video (OpenCV/FFmpeg could not decode a frame)");
    }
    const double f = cap_.get(cv::CAP_PROP_FPS);
    fps_ = s.fps ? *s.fps : (f > 0 && f <= 1000 ? f : d.fps);
    format_ = s.format.value_or(d.format);
    if (s.width) target_ = {*s.width, *s.height};
    first_ = conform(first_, format_, target_);
    size_ = first_.size();
    channels_ = first_.channels();
  }
  ReadStatus read(CapturedFrame& out) override {
    if (!first_.empty()) {
      out.image = std::move(first_);
      first_.release();
      return ReadStatus::Frame;
    }
    cv::Mat raw;
    if (!cap_.read(raw) || raw.empty()) {
      if (!loop_) return ReadStatus::Finished;
      cap_.release();
      if (!cap_.open(spec_.path, cv::CAP_ANY) || !cap_.read(raw) || raw.empty()) {
        error_ = "cannot read '" + spec_.path + "' again from its start";
        return ReadStatus::Failed;
      }
      ++loops_;
    }
    out.image = conform(raw, format_, target_.width > 0 ? target_ : size_);
    return ReadStatus::Frame;
  }
  double rate_hz() const override { return fps_; }
  cv::Size size() const override { return size_; }
  std::string encoding() const override { return encoding_of(format_, channels_); }
  std::string describe() const override {
    return "video " + spec_.path + " (" + std::to_string(size_.width) + "x" + std::to_string(size_.height) + " @ " +
           std::to_string(fps_).substr(0, 5) + " Hz" + (loop_ ? ", loop" : "") + ")";
  }
  std::string error() const override { return error_; }

 private:
  SourceSpec spec_;
  bool loop_;
  cv::VideoCapture cap_;
  cv::Mat first_;
  double fps_ = 30;
  PixelFormat format_ = PixelFormat::Native;
  cv::Size target_{0, 0}, size_;
  int channels_ = 3;
  uint64_t loops_ = 0;
  std::string error_;
};

class ImagesSource : public FrameSource {
 public:
  ImagesSource(const SourceSpec& s, const SourceDefaults& d)
      : spec_(s), files_(list_images(s.path)), loop_(s.loop.value_or(d.loop)), fps_(s.fps.value_or(d.fps)),
        format_(s.format.value_or(d.format)) {
    cv::Mat first = cv::imread(files_.front(), cv::IMREAD_UNCHANGED);
    if (first.empty()) throw IoError(s.origin + ": '" + files_.front() + "' is not a readable image");
    if (s.width) target_ = {*s.width, *s.height};
    first = conform(first, format_, target_);
    size_ = first.size();
    channels_ = first.channels();
  }
  ReadStatus read(CapturedFrame& out) override {
    for (size_t tries = 0; tries < files_.size(); ++tries) {
      if (next_ >= files_.size()) {
        if (!loop_) return ReadStatus::Finished;
        next_ = 0;
      }
      const auto& path = files_[next_++];
      cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
      if (img.empty()) {
        if (limiter_.allow()) spdlog::warn("{}: skipping '{}': not a readable image", spec_.origin, path);
        continue;
      }
      out.image = conform(img, format_, size_);  // one size for the whole stream
      return ReadStatus::Frame;
    }
    error_ = "no readable image left in '" + spec_.path + "'";
    return ReadStatus::Failed;
  }
  double rate_hz() const override { return fps_; }
  cv::Size size() const override { return size_; }
  std::string encoding() const override { return encoding_of(format_, channels_); }
  std::string describe() const override {
    return "images " + spec_.path + " (" + std::to_string(files_.size()) + " files, " + std::to_string(size_.width) + "x" +
           std::to_string(size_.height) + " @ " + std::to_string(fps_).substr(0, 5) + " Hz" + (loop_ ? ", loop" : "") + ")";
  }
  std::string error() const override { return error_; }

 private:
  SourceSpec spec_;
  std::vector<std::string> files_;
  bool loop_;
  double fps_;
  PixelFormat format_;
  cv::Size target_{0, 0}, size_;
  int channels_ = 3;
  size_t next_ = 0;
  std::string error_;
  log::RateLimiter limiter_;
};

}  // namespace

std::unique_ptr<FrameSource> open_source(const SourceSpec& spec, const SourceDefaults& defaults) {
  switch (spec.kind) {
    case SourceKind::Sim: return std::make_unique<SimSource>(spec, defaults);
    case SourceKind::SimLive: return std::make_unique<SimLiveSource>(spec, defaults);
    case SourceKind::V4l2: return std::make_unique<V4l2Source>(spec, defaults);
    case SourceKind::Video: return std::make_unique<VideoSource>(spec, defaults);
    case SourceKind::Images: return std::make_unique<ImagesSource>(spec, defaults);
  }
  throw InvalidInput(spec.origin + ": unknown source kind");
}

}  // namespace tactile::camera
