// A Cyclone DDS writer of DisplacementFields (idlc's C type) that interleaves good fields with inconsistent
// ones: dx shorter than rows*cols, dy longer, NaN and infinite values, a 0x30 grid, an absurd 5000x5000 grid
// with no data, an invalid stamp. Exactly --good good ones are sent, each followed by one bad one.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "tactile/rawdds/rawdds.hpp"
#include "tactile/rawdds/typed.hpp"
#include "tactile_msgs/msg/DisplacementField.h"

int main(int argc, char** argv) {
  const int good = argc > 1 ? std::atoi(argv[1]) : 10;
  const auto* desc = tactile::rawdds::ros_descriptor("tactile_msgs/msg/DisplacementField");
  tactile::rawdds::Participant p;
  dds_entity_t topic = dds_create_topic(p.handle(), desc, "rt/tactile/test/displacement", nullptr, nullptr);
  dds_qos_t* qos = tactile::rawdds::make_qos({.reliable = true, .transient_local = true, .depth = 100});
  dds_entity_t w = dds_create_writer(p.handle(), topic, qos, nullptr);
  if (topic < 0 || w < 0) return 2;
  for (int i = 0; i < 500; ++i) {  // wait up to 5 s for the sink
    dds_publication_matched_status_t st;
    dds_get_publication_matched_status(w, &st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::vector<float> dx(900, 0.5f), dy(900, -0.25f);
  auto send = [&](uint32_t rows, uint32_t cols, std::vector<float> x, std::vector<float> y, uint32_t nanosec = 0) {
    tactile_msgs_msg_DisplacementField m{};
    m.header.stamp.sec = 1;
    m.header.stamp.nanosec = nanosec;
    m.header.frame_id = const_cast<char*>("test");
    m.sensor = const_cast<char*>("test");
    m.rows = rows;
    m.cols = cols;
    m.dx._buffer = x.data();
    m.dx._length = m.dx._maximum = static_cast<uint32_t>(x.size());
    m.dy._buffer = y.data();
    m.dy._length = m.dy._maximum = static_cast<uint32_t>(y.size());
    m.markers_expected = 180;
    m.markers_tracked = 170;
    dds_write(w, &m);
  };
  for (int i = 0; i < good; ++i) {
    send(30, 30, dx, dy);
    switch (i % 6) {
      case 0: send(30, 30, std::vector<float>(899, 0.f), dy); break;
      case 1: send(30, 30, dx, std::vector<float>(901, 0.f)); break;
      case 2: { auto x = dx; x[17] = std::nanf(""); send(30, 30, x, dy); break; }
      case 3: { auto y = dy; y[5] = INFINITY; send(30, 30, dx, y); break; }
      case 4: send(0, 30, {}, {}); break;
      case 5: send(30, 30, dx, dy, 2'000'000'000u); break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  std::printf("sent %d good and %d bad\n", good, good);
  return 0;
}
