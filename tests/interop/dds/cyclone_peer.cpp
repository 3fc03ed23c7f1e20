// Cyclone DDS side of the cross-vendor tests, with the C types idlc generates: publishes the fixture of a type
// as a typed sample (pub), or takes typed samples and checks every field against the fixture (sub). The typed
// sample is turned into bytes with Cyclone's own serializer for the comparison, so a field Cyclone misread
// would show. The sub also checks the remote writer's wire topic and type names in discovery.
#include <cstdio>

#include "fixtures.hpp"
#include "peer_common.hpp"
#include "tactile/rawdds/discovery.hpp"
#include "tactile/rawdds/typed.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Cyclone DDS interop peer"};
  PeerOptions o;
  add_peer_options(app, o);
  CLI11_PARSE(app, argc, argv);
  try {
    const auto& type = tactile::typesys::TypeRegistry::builtin().at(o.type);
    const auto expected = tactile::test::make_fixture(type, o.seed);
    const dds_topic_descriptor_t* desc = tactile::rawdds::ros_descriptor(o.type);
    if (desc == nullptr) throw std::runtime_error("no Cyclone descriptor for " + o.type);
    if (type.dds_name() != desc->m_typename) {
      std::fprintf(stderr, "FAIL descriptor type name %s, expected %s\n", desc->m_typename, type.dds_name().c_str());
      return 1;
    }
    tactile::rawdds::Participant participant;
    const std::string wire_topic = "rt/" + o.topic;
    dds_entity_t topic = TACTILE_CYCLONE_CHECK(dds_create_topic(participant.handle(), desc, wire_topic.c_str(), nullptr, nullptr));
    // Transient local: samples written before the reader side finished matching still reach it.
    dds_qos_t* qos = tactile::rawdds::make_qos({.reliable = true, .transient_local = true, .depth = 10});
    if (o.mode == "pub") {
      dds_entity_t w = TACTILE_CYCLONE_CHECK(dds_create_writer(participant.handle(), topic, qos, nullptr));
      auto matched = [&] {
        dds_publication_matched_status_t st;
        dds_get_publication_matched_status(w, &st);
        return st.current_count;
      };
      if (!wait_until(o.timeout_s, [&] { return matched() > 0; })) {
        std::fprintf(stderr, "FAIL no subscriber matched within %.0f s\n", o.timeout_s);
        return 1;
      }
      void* sample = tactile::rawdds::deserialize_sample(desc, tactile::typesys::encode_cdr(type, expected));
      for (int i = 0; i < o.count; ++i) {
        TACTILE_CYCLONE_CHECK(dds_write(w, sample));
        std::this_thread::sleep_for(std::chrono::milliseconds(o.period_ms));
      }
      dds_sample_free(sample, desc, DDS_FREE_ALL);
      dds_wait_for_acks(w, DDS_MSECS(300));
      wait_until(3.0, [&] { return matched() == 0; });  // the subscriber leaves once it has them all
      std::printf("OK published %d\n", o.count);
      return 0;
    }
    dds_entity_t r = TACTILE_CYCLONE_CHECK(dds_create_reader(participant.handle(), topic, qos, nullptr));
    tactile::rawdds::Discovery discovery(participant);
    tactile::test::Tally tally;
    wait_until(o.timeout_s, [&] {
      void* samples[1] = {nullptr};
      dds_sample_info_t info[1];
      while (dds_take(r, samples, info, 1, 1) > 0) {
        if (info[0].valid_data) {
          tally.check(type, expected, tactile::rawdds::serialize_sample(desc, samples[0]));
        }
        dds_return_loan(r, samples, 1);
      }
      return tally.good + tally.bad >= o.count;
    });
    // Stay a moment so the acknowledgements of the last samples reach the writer.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    // The writer as discovery shows it: ROS 2 wire names.
    bool names_ok = false;
    wait_until(2.0, [&] {
      discovery.update(std::chrono::milliseconds(50));
      for (const auto& e : discovery.endpoints()) {
        if (e.is_writer && e.topic == wire_topic && e.type == type.dds_name()) names_ok = true;
      }
      return names_ok;
    });
    if (tally.good + tally.bad < o.count || tally.bad > 0 || !names_ok) {
      std::fprintf(stderr, "FAIL received %d good, %d bad of %d; names in discovery %s; first difference: %s\n",
                   tally.good, tally.bad, o.count, names_ok ? "ok" : "WRONG or missing", tally.first_error.c_str());
      return 1;
    }
    std::printf("OK received %d, every field equal, wire names %s / %s\n", tally.good, wire_topic.c_str(), type.dds_name().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL %s\n", e.what());
    return 1;
  }
}
