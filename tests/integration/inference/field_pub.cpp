// inference-field-pub: publishes a deterministic stream of DisplacementFields for the inference tests and
// benchmark - synthetic (test_models.hpp's synthetic_field) or from authors' CSV windows - with stamps from a
// fixed start (so two runs publish identical messages) and scripted faults: dropped fields, duplicates,
// out-of-order stamps, gaps, a grid change, NaN values.
//
//   inference-field-pub --sensor left --count 90 --rate 30 --drop 40 --gap 60:0.5 --duplicate 70
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <thread>

#include "../../unit/classifier/test_models.hpp"
#include "tactile/cli/main.hpp"
#include "tactile/core/shutdown.hpp"
#include "tactile/dataset/csv.hpp"
#include "tactile/dds/convert.hpp"
#include "tactile/dds/pubsub.hpp"

namespace {

std::pair<int, double> parse_pair(const std::string& s, const char* what) {
  const auto colon = s.find(':');
  if (colon == std::string::npos) throw tactile::InvalidInput(std::string(what) + " '" + s + "' is not INDEX:VALUE");
  return {std::stoi(s.substr(0, colon)), std::stod(s.substr(colon + 1))};
}

}  // namespace

int main(int argc, char** argv) {
  return tactile::cli::run_main("inference-field-pub", [&] {
    CLI::App app{"Publish a deterministic DisplacementField stream on tactile/<sensor>/displacement (tests)."};
    std::vector<std::string> sensors{"left"};
    int count = 60, domain = -1, grid_at = -1, grid_side = 20;
    uint32_t seed = 1;
    double rate = 30.0, wall_rate = 0.0, stamp0 = 1'700'000'000.0, wait_s = 10.0, settle_s = 1.0, linger_s = 1.0;
    bool now_stamps = false;
    std::vector<int> drop, duplicate, nan_at;
    std::vector<std::string> gaps, back, csv;
    app.add_option("-s,--sensor", sensors, "sensor(s) to publish for (same stream on each)")->delimiter(',');
    app.add_option("-n,--count", count, "fields to publish")->capture_default_str();
    app.add_option("-r,--rate", rate, "fields per second, wall clock and stamps")->capture_default_str();
    app.add_option("--wall-rate", wall_rate,
                   "fields sent per second of wall clock, stamps still at --rate (0: --rate); slower sending keeps "
                   "a busy machine from making a service skip windows")
        ->capture_default_str();
    app.add_option("--seed", seed, "synthetic field seed")->capture_default_str();
    app.add_option("--stamp0", stamp0, "stamp of field 0, seconds")->capture_default_str();
    app.add_flag("--now", now_stamps, "stamp each field with the wall clock when it is sent (latency benchmark)");
    app.add_option("--csv", csv, "authors' CSV window(s) to publish instead of synthetic fields (frames in order, repeated)");
    app.add_option("--drop", drop, "indices of fields not to send")->delimiter(',');
    app.add_option("--duplicate", duplicate, "indices of fields sent twice")->delimiter(',');
    app.add_option("--nan", nan_at, "indices of fields sent with a NaN value")->delimiter(',');
    app.add_option("--gap", gaps, "INDEX:SECONDS - from this field on, stamps and sending are delayed")->delimiter(',');
    app.add_option("--back", back, "INDEX:SECONDS - this field is sent with a stamp SECONDS older (out of order)")
        ->delimiter(',');
    app.add_option("--grid-at", grid_at, "from this field on, send a grid-side x grid-side field");
    app.add_option("--grid-side", grid_side, "grid side used from --grid-at")->capture_default_str();
    app.add_option("-w,--wait", wait_s, "seconds to wait for a subscriber per sensor")->capture_default_str();
    app.add_option("--settle", settle_s, "seconds to wait after matching, before the first field")->capture_default_str();
    app.add_option("--linger", linger_s, "seconds to stay after the last field")->capture_default_str();
    tactile::cli::add_domain_option(app, domain);
    CLI11_PARSE(app, argc, argv);

    std::vector<tactile::Field> frames;
    for (const auto& f : csv) {
      auto w = tactile::dataset::read_authors_csv(f);
      frames.insert(frames.end(), w.begin(), w.end());
    }
    std::map<int, double> gap_at, back_at;
    for (const auto& g : gaps) gap_at.insert(parse_pair(g, "--gap"));
    for (const auto& b : back) back_at.insert(parse_pair(b, "--back"));
    const std::set<int> drops(drop.begin(), drop.end()), dups(duplicate.begin(), duplicate.end()),
        nans(nan_at.begin(), nan_at.end());

    tactile::install_shutdown_handlers();
    tactile::dds::ParticipantOptions po;
    po.name = "inference-field-pub";
    if (domain >= 0) po.domain = domain;
    tactile::dds::Participant p(po);
    using Msg = tactile_msgs::msg::DisplacementField;
    std::vector<std::unique_ptr<tactile::dds::Publisher<Msg>>> pubs;
    for (const auto& s : sensors)
      pubs.push_back(std::make_unique<tactile::dds::Publisher<Msg>>(p, tactile::dds::sensor_topic(s, "displacement"),
                                                                    tactile::dds::qos(tactile::dds::QosPreset::Sensor)));
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1000));
    for (auto& pub : pubs)
      while (pub->matched() == 0 && std::chrono::steady_clock::now() < until && !tactile::shutdown_requested())
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (auto& pub : pubs)
      if (pub->matched() == 0) throw tactile::Error("no subscriber on '" + pub->topic() + "' after " + std::to_string(wait_s) + " s");
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int64_t>(settle_s * 1000)));

    const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / (wall_rate > 0 ? wall_rate : rate)));
    auto next = std::chrono::steady_clock::now();
    double offset_s = 0.0;  // accumulated gaps
    int sent = 0;
    for (int n = 0; n < count && !tactile::shutdown_requested(); ++n) {
      if (auto g = gap_at.find(n); g != gap_at.end()) {
        offset_s += g->second;
        next += std::chrono::nanoseconds(static_cast<int64_t>(g->second * 1e9));
      }
      std::this_thread::sleep_until(next);
      next += period;
      if (drops.count(n)) continue;
      tactile::Field f;
      if (!frames.empty()) {
        f = frames[static_cast<size_t>(n) % frames.size()];
      } else if (grid_at >= 0 && n >= grid_at) {
        f = tactile::test::synthetic_field(n, seed, grid_side, grid_side);
      } else {
        f = tactile::test::synthetic_field(n, seed);
      }
      if (nans.count(n)) f.dx[f.dx.size() / 2] = std::numeric_limits<float>::quiet_NaN();
      tactile::dds::FieldMeta meta;
      meta.frame_id = "fv_optical";
      meta.frame_index = static_cast<uint64_t>(n);
      // Integer nanoseconds: a double of ~1.7e18 ns would round stamps to 256 ns.
      int64_t t = std::llround(stamp0 * 1e9) + std::llround(static_cast<double>(n) * 1e9 / rate) + std::llround(offset_s * 1e9);
      if (auto b = back_at.find(n); b != back_at.end()) t -= std::llround(b->second * 1e9);
      meta.stamp = now_stamps ? tactile::now_stamp() : tactile::from_nanoseconds(t);
      for (size_t i = 0; i < pubs.size(); ++i) {
        meta.sensor = sensors[i];
        const Msg m = tactile::dds::to_msg(f, meta);
        pubs[i]->publish(m);
        if (dups.count(n)) pubs[i]->publish(m);
      }
      ++sent;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int64_t>(linger_s * 1000)));
    std::printf("sent %d fields per sensor\n", sent);
    return 0;
  });
}
