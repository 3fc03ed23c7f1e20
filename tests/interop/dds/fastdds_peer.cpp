// Fast DDS side of the cross-vendor tests: publishes the fixture of a type with the generated Fast DDS type
// (pub), or receives samples with it and checks every field against the fixture (sub).
#include <atomic>
#include <cstdio>
#include <mutex>

#include "fixtures.hpp"
#include "peer_common.hpp"
#include "tactile/dds/generic.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Fast DDS interop peer"};
  PeerOptions o;
  add_peer_options(app, o);
  CLI11_PARSE(app, argc, argv);
  try {
    const auto& type = tactile::typesys::TypeRegistry::builtin().at(o.type);
    const auto expected = tactile::test::make_fixture(type, o.seed);
    tactile::dds::Participant participant({.name = "interop-fastdds"});
    // Transient local: samples written before the reader side finished matching still reach it.
    const tactile::dds::QosSpec q{.reliable = true, .transient_local = true, .depth = 10};
    if (o.mode == "pub") {
      tactile::dds::GenericWriter w(participant, o.topic, o.type, q);
      if (w.wire_type() != type.dds_name()) {
        std::fprintf(stderr, "FAIL wire type name %s, expected %s\n", w.wire_type().c_str(), type.dds_name().c_str());
        return 1;
      }
      if (!wait_until(o.timeout_s, [&] { return w.matched() > 0; })) {
        std::fprintf(stderr, "FAIL no subscriber matched within %.0f s\n", o.timeout_s);
        return 1;
      }
      const auto bytes = tactile::typesys::encode_cdr(type, expected);
      for (int i = 0; i < o.count; ++i) {
        w.write(bytes);
        std::this_thread::sleep_for(std::chrono::milliseconds(o.period_ms));
      }
      w.wait_for_acks(std::chrono::milliseconds(300));
      wait_until(3.0, [&] { return w.matched() == 0; });  // the subscriber leaves once it has them all
      std::printf("OK published %d\n", o.count);
      return 0;
    }
    std::mutex mutex;
    tactile::test::Tally tally;
    tactile::dds::GenericReader r(participant, o.topic, o.type, q, [&](std::vector<uint8_t> bytes, int64_t) {
      std::lock_guard<std::mutex> lock(mutex);
      tally.check(type, expected, bytes);
    });
    const bool done = wait_until(o.timeout_s, [&] {
      std::lock_guard<std::mutex> lock(mutex);
      return tally.good + tally.bad >= o.count;
    });
    // Stay a moment so the acknowledgements of the last samples reach the writer.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::lock_guard<std::mutex> lock(mutex);
    if (!done || tally.bad > 0) {
      std::fprintf(stderr, "FAIL received %d good, %d bad of %d; first difference: %s\n", tally.good, tally.bad,
                   o.count, tally.first_error.c_str());
      return 1;
    }
    std::printf("OK received %d, every field equal\n", tally.good);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL %s\n", e.what());
    return 1;
  }
}
