#pragma once
// Command-line options the classifier and predictor programs share: the sensors, the event window (rate,
// length, gap, tolerance), the cadence, Diagnostics and the input topic. Header-only over CLI11, for mains.
#include <CLI/CLI.hpp>

#include <chrono>
#include <string>
#include <vector>

namespace tactile::services {

/// What the options write before the config can take it (the sensor list replaces the default only if
/// given; the Diagnostics period is in ms on the command line).
struct StreamCli {
  std::vector<std::string> sensors;
  int diagnostics_ms = 1000;

  /// Moves the parsed values into `config` (ClassifierConfig, PredictorConfig).
  template <class Config>
  void apply(Config& config) const {
    if (!sensors.empty()) config.sensors = sensors;
    config.diagnostics_period = std::chrono::milliseconds(diagnostics_ms);
  }
};

/// Registers the shared options on `app`; `output_noun` words --every ("publish an event", "predict").
template <class Config>
void add_stream_options(CLI::App& app, Config& c, StreamCli& cli, const std::string& every_what) {
  cli.diagnostics_ms = static_cast<int>(c.diagnostics_period.count());
  app.add_option("-s,--sensor", cli.sensors, "sensor name(s) to serve; repeat or comma-separate (default left)")
      ->delimiter(',');
  app.add_option("--every", c.every, every_what + " every N accepted fields (2: 15 Hz on a 30 Hz stream)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--input-rate", c.window.source_rate_hz, "nominal rate of the fields, Hz")->capture_default_str();
  app.add_option("--window", c.window.length_s, "history kept per sensor, s")->capture_default_str();
  app.add_option("--max-gap", c.window.max_gap_s, "a longer gap between fields restarts the window, s")
      ->capture_default_str();
  app.add_option("--tolerance", c.window.tolerance,
                 "a field within this fraction of a period of a sample time is used as is (else interpolated)")
      ->capture_default_str();
  app.add_option("--stale-after", c.stale_after_s, "Diagnostics STALE after this long without a field, s")
      ->capture_default_str();
  app.add_option("--diagnostics-period", cli.diagnostics_ms, "ms between Diagnostics reports")
      ->capture_default_str()
      ->check(CLI::Range(10, 3600000));
  app.add_option("--input", c.input_leaf, "input topic leaf: tactile/<sensor>/<leaf>")->capture_default_str();
}

}  // namespace tactile::services
