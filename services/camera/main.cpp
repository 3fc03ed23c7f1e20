// tactile-camera: the camera sensor service (see tactile/services/camera.hpp and docs/sensors.md).
#include <optional>

#include "tactile/cli/main.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dds/validate.hpp"
#include "tactile/services/camera.hpp"

int main(int argc, char** argv) {
  using namespace tactile;
  return cli::run_main("tactile-camera", [&] {
    CLI::App app{
        "The camera sensor service: publishes sensor_msgs/Image on tactile/<sensor>/image_raw (QoS sensor,\n"
        "header.stamp = capture time, frame_id = <sensor>_optical) and tactile_msgs/Diagnostics on diagnostics.\n"
        "\n"
        "SOURCE (the part after NAME= in --sensor), optionally followed by ,key=value options:\n"
        "  sim[:CLASSES]       simulated FingerVision playing scripted episodes of the 7 contact events.\n"
        "                      CLASSES: all (default) or names/ids joined by '+', e.g. sim:rolling+stable.\n"
        "                      keys: order=cycle|random, seed=N, objects=training|held_out|all, object=NAME,\n"
        "                      episodes=N (0 endless), preset=clean|typical|worst, size=640x480|320x240,\n"
        "                      encoding=bgr8|mono8, fps=HZ\n"
        "  sim-live            simulator driven by tactile_msgs/ContactState on tactile/<sensor>/contact_state\n"
        "                      (no contact until a message arrives). keys: seed, preset, size, encoding, fps\n"
        "  v4l2:/dev/videoN    a camera through OpenCV's V4L2 backend. keys: width, height, fps, fourcc=MJPG|YUYV,\n"
        "                      encoding\n"
        "  video:FILE          .mp4/.m4v/.avi at its native rate (or --as-fast-as-consumed). keys: loop=0|1, fps,\n"
        "                      encoding, size\n"
        "  images:FOLDER       the folder's .png/.jpg files in name order. keys: loop=0|1, fps, encoding, size\n"
        "  /dev/videoN, FILE.mp4, FOLDER   the same, the kind guessed from the path\n"
        "Examples:\n"
        "  tactile camera --sensor left=sim\n"
        "  tactile camera --sensor left=sim:translational_slip+rolling,seed=4 --sensor right=video:/data/x.mp4,loop=1\n"
        "  tactile camera --sensor left=v4l2:/dev/video0,width=640,height=480,fps=30\n"
        "  tactile camera --config deploy/cameras.yaml\n"
        "Without --sensor or --config: --sensor left=sim. The process ends by itself when every source has ended\n"
        "(files and folders without loop, sim with episodes=N); otherwise on SIGINT/SIGTERM.\n"
        "Diagnostics per sensor: OK while frames flow, STALE when none came for --stale-after (or 5 periods),\n"
        "ERROR while the source fails (it is reopened); counters frames, dropped_frames, late_frames,\n"
        "source_failures (and contact_states for sim-live). See docs/sensors.md."};
    std::vector<std::string> sensor_args;
    std::string config_file, size, encoding;
    cli::ServiceOptions common;
    std::optional<double> rate;
    std::optional<uint64_t> seed;
    bool loop = false, fast = false;
    double stale_s = 1.0;
    app.add_option("-s,--sensor", sensor_args, "NAME=SOURCE, repeatable: a sensor and where its frames come from");
    app.add_option("-c,--config", config_file,
                   "YAML file: defaults (rate, size, encoding, loop, seed, as_fast_as_consumed) and sensors: {NAME: "
                   "SOURCE or {source: SOURCE, key: value...}}; --sensor adds to it");
    app.add_option("-r,--rate", rate, "frames per second of every sensor that sets no fps= (default: the source's own; sim 30)")
        ->check(CLI::Range(0.01, 1000.0));
    app.add_option("--size", size, "default image size of simulated sensors (640x480, the default, or 320x240) and the size asked of V4L2 devices; files keep theirs unless a sensor says size=WxH");
    app.add_option("--encoding", encoding, "bgr8, mono8 or native (default: the source's; sim bgr8)")
        ->check(CLI::IsMember({"bgr8", "mono8", "native"}));
    app.add_flag("--loop", loop, "loop video files and image folders (per sensor: loop=1)");
    app.add_option("--seed", seed, "default seed of simulated sensors (default 1)");
    app.add_flag("--as-fast-as-consumed", fast,
                 "publish the next frame only when every reliable reader acknowledged the previous one (reliable "
                 "keep-last-1 writer; nothing is sent before a reader matched). For replaying files into a pipeline "
                 "that must see every frame; readers should subscribe reliably");
    app.add_option("--stale-after", stale_s, "seconds without a frame before a sensor is reported STALE")
        ->check(CLI::Range(0.05, 3600.0))
        ->capture_default_str();
    cli::add_service_options(app, common);
    tactile::cli::parse(app, argc, argv);
    log::init("camera", common.log_level);

    camera::CameraConfig cfg;
    if (!config_file.empty()) cfg = camera::load_config(config_file);
    if (rate) cfg.defaults.fps = *rate;
    if (!size.empty()) std::tie(cfg.defaults.width, cfg.defaults.height) = camera::parse_size(size, "--size");
    if (!encoding.empty()) cfg.defaults.format = camera::parse_format(encoding, "--encoding");
    if (loop) cfg.defaults.loop = true;
    if (seed) cfg.defaults.seed = *seed;
    for (const auto& a : sensor_args) cfg.sensors.push_back(camera::parse_sensor(a));
    if (cfg.sensors.empty()) cfg.sensors.push_back(camera::parse_sensor("left=sim", "default sensor"));

    camera::ServiceOptions so;
    so.as_fast_as_consumed = fast || cfg.as_fast_as_consumed.value_or(false);
    // A rate from the command line or the file applies to every sensor that does not set fps= itself.
    if (rate || cfg.given.count("rate") || cfg.given.count("fps")) {
      for (auto& s : cfg.sensors) {
        if (!s.source.fps) s.source.fps = cfg.defaults.fps;
      }
    }
    so.stale_after = std::chrono::milliseconds(static_cast<int64_t>(stale_s * 1000));

    install_shutdown_handlers();
    auto sources = camera::open_sensors(cfg.sensors, cfg.defaults);
    tactile::dds::ParticipantOptions po;
    po.name = "camera";
    po.domain = common.domain_id();
    po.profile = common.profile;
    // Every image sent to a reader on this host goes through the participant's shared-memory segment; Fast
    // DDS's default (512 KB) holds half a 640x480 bgr8 frame and silently drops fragments when full
    // (docs/dds.md, "Image loss"): size it for a history depth of every sensor's frames.
    uint64_t frame_bytes = 0;
    for (const auto& s : sources) {
      const int area = s.source->size().area();  // 0 if a device does not say before its first frame
      const int bpp = tactile::dds::bytes_per_pixel(s.source->encoding());
      frame_bytes += static_cast<uint64_t>(area > 0 ? area : 640 * 480) * static_cast<uint64_t>(bpp > 0 ? bpp : 3) +
                     4096;  // + header, names
    }
    po.shm_segment_bytes =
        tactile::dds::shm_segment_for(frame_bytes, tactile::dds::qos(tactile::dds::QosPreset::Sensor).depth);
    tactile::dds::Participant participant(po);
    camera::CameraService service(participant, std::move(sources), so);
    service.start();
    service.run();
    service.stop();
    for (const auto& s : service.status()) {
      spdlog::info("sensor '{}': {} frames, {} dropped, {} late, {} source failures", s.name, s.stats.frames,
                   s.stats.dropped, s.stats.late, s.stats.failures);
    }
    return 0;
  });
}
