// Round trips through tactile::mcap: what the Writer writes, the Reader reads back, sequentially and by
// index, for every compression; chunking, statistics, time ranges, channel filters, metadata, threads,
// splitting.
#include <gtest/gtest.h>

#include <thread>

#include "tactile/core/error.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/mcap/recover.hpp"
#include "tactile/mcap/writer.hpp"
#include "util.hpp"

using namespace tactile::mcap;
using namespace tactile::mcap::test;

namespace {

std::vector<Written> read_all_sequential(Reader& r, SequentialResult* res = nullptr, const ReadOptions& o = {}) {
  std::vector<Written> got;
  RecordVisitor v;
  v.on_message = [&](const Channel& c, const MessageView& m) {
    EXPECT_EQ(c.id, m.channel_id);
    got.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, std::string(m.bytes())});
  };
  SequentialResult r2 = r.read_sequential(v, o);
  if (res) *res = r2;
  return got;
}

std::vector<Written> read_all_indexed(Reader& r, const ReadOptions& o = {}) {
  std::vector<Written> got;
  r.read_indexed(
      [&](const Channel&, const MessageView& m) {
        got.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, std::string(m.bytes())});
      },
      o);
  return got;
}

void expect_same(const std::vector<Written>& a, const std::vector<Written>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].channel, b[i].channel) << i;
    EXPECT_EQ(a[i].sequence, b[i].sequence) << i;
    EXPECT_EQ(a[i].log_time, b[i].log_time) << i;
    EXPECT_EQ(a[i].publish_time, b[i].publish_time) << i;
    EXPECT_EQ(a[i].data, b[i].data) << i;
  }
}

class Compressions : public ::testing::TestWithParam<Compression> {};

}  // namespace

TEST_P(Compressions, RoundTripSequentialAndIndexed) {
  WriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size = 2000;  // many chunks
  std::string path = tmp_path(
      "roundtrip_" +
      (compression_name(GetParam()).empty() ? std::string("none") : std::string(compression_name(GetParam()))) +
      ".mcap");
  auto written = write_sample(path, opt, 301);

  Reader r(path);
  EXPECT_EQ(r.header().profile, "ros2");
  SequentialResult res;
  auto seq = read_all_sequential(r, &res);
  expect_same(written, seq);
  EXPECT_TRUE(res.data_end_found);
  EXPECT_TRUE(res.footer_found);
  EXPECT_NE(res.data_crc_stored, 0u);
  EXPECT_EQ(res.data_crc_stored, res.data_crc_computed);
  EXPECT_GT(res.chunks, 5u);

  expect_same(written, read_all_indexed(r));

  const Summary& s = r.summary();
  ASSERT_TRUE(s.statistics);
  EXPECT_EQ(s.statistics->message_count, 301u);
  EXPECT_EQ(s.statistics->chunk_count, res.chunks);
  EXPECT_EQ(s.statistics->schema_count, 2u);
  EXPECT_EQ(s.statistics->channel_count, 2u);
  EXPECT_EQ(s.statistics->channel_message_counts.at(1), 151u);
  EXPECT_EQ(s.statistics->channel_message_counts.at(2), 150u);
  EXPECT_EQ(s.statistics->message_start_time, written.front().log_time);
  EXPECT_EQ(s.statistics->message_end_time, written.back().log_time);
  EXPECT_EQ(s.chunk_indexes.size(), res.chunks);
  EXPECT_EQ(s.schemas.at(2).name, "sensor_msgs/msg/Image");
  EXPECT_EQ(s.schemas.at(2).encoding, "ros2msg");
  EXPECT_EQ(s.channels.at(2).topic, "/tactile/left/image_raw");
  EXPECT_EQ(s.channels.at(2).message_encoding, "cdr");
  EXPECT_TRUE(s.channels.at(2).metadata.count("offered_qos_profiles"));
  for (const auto& ci : s.chunk_indexes) EXPECT_EQ(ci.compression, compression_name(GetParam()));
  // Summary groups are indexed by Summary Offset records.
  std::set<uint8_t> groups;
  for (const auto& so : s.summary_offsets) groups.insert(so.group_opcode);
  EXPECT_TRUE(groups.count(static_cast<uint8_t>(Opcode::Schema)));
  EXPECT_TRUE(groups.count(static_cast<uint8_t>(Opcode::Channel)));
  EXPECT_TRUE(groups.count(static_cast<uint8_t>(Opcode::Statistics)));
  EXPECT_TRUE(groups.count(static_cast<uint8_t>(Opcode::ChunkIndex)));

  DoctorReport d = doctor(path);
  EXPECT_TRUE(d.ok) << (d.problems.empty() ? "" : d.problems.front());
  EXPECT_EQ(d.messages, 301u);
}

INSTANTIATE_TEST_SUITE_P(All, Compressions, ::testing::Values(Compression::Zstd, Compression::Lz4, Compression::None),
                         compression_param_name);

TEST(McapWriter, SynchronousModeWritesTheSameContent) {
  WriterOptions opt;
  opt.background = false;
  opt.chunk_size = 3000;
  std::string path = tmp_path("sync.mcap");
  auto written = write_sample(path, opt, 100);
  Reader r(path);
  expect_same(written, read_all_sequential(r));
  EXPECT_TRUE(doctor(path).ok);
}

TEST(McapWriter, EmptyFileIsValid) {
  std::string path = tmp_path("empty.mcap");
  {
    Writer w(path);
    w.close();
  }
  Reader r(path);
  SequentialResult res;
  EXPECT_TRUE(read_all_sequential(r, &res).empty());
  EXPECT_EQ(r.summary().statistics->message_count, 0u);
  EXPECT_EQ(r.summary().statistics->message_start_time, 0u);
  auto d = doctor(path);
  EXPECT_TRUE(d.ok) << (d.problems.empty() ? "" : d.problems.front());
}

TEST(McapReader, IndexedReadHonoursTimeRangeAndChannels) {
  WriterOptions opt;
  opt.chunk_size = 1500;
  std::string path = tmp_path("range.mcap");
  auto written = write_sample(path, opt, 200);
  Reader r(path);
  ReadOptions o;
  o.start_time = written[50].log_time;
  o.end_time = written[149].log_time;
  o.channels = {2};
  std::vector<Written> expected;
  for (const auto& w : written) {
    if (w.log_time >= o.start_time && w.log_time <= o.end_time && w.channel == 2) expected.push_back(w);
  }
  EXPECT_EQ(expected.size(), 50u);
  expect_same(expected, read_all_indexed(r, o));
  expect_same(expected, read_all_sequential(r, nullptr, o));
}

TEST(McapReader, IndexedReadSortsOutOfOrderLogTimes) {
  std::string path = tmp_path("unordered.mcap");
  {
    WriterOptions opt;
    opt.chunk_size = 200;
    Writer w(path, opt);
    uint16_t c = w.add_channel(0, "/x", "cdr");
    // Two interleaved "publishers" whose log times go back and forth across chunks.
    for (uint64_t t : {50, 10, 60, 20, 70, 30, 80, 40}) {
      std::string d(100, static_cast<char>(t));
      w.write(c, t, t, d.data(), d.size());
    }
  }
  Reader r(path);
  auto got = read_all_indexed(r);
  ASSERT_EQ(got.size(), 8u);
  for (size_t i = 1; i < got.size(); ++i) EXPECT_LE(got[i - 1].log_time, got[i].log_time);
}

TEST(McapWriter, MetadataAndIdsAndErrors) {
  std::string path = tmp_path("meta.mcap");
  {
    Writer w(path);
    uint16_t s = w.add_schema("a/msg/B", "ros2msg", "int32 x\n");
    EXPECT_EQ(w.add_schema("a/msg/B", "ros2msg", "int32 x\n"), s);  // identical: same id
    EXPECT_THROW(w.add_schema(Schema{s, "other/msg/C", "ros2msg", ""}), tactile::InvalidInput);
    EXPECT_THROW(w.add_channel(77, "/t", "cdr"), tactile::InvalidInput);
    uint16_t c = w.add_channel(Channel{42, s, "/t", "cdr", {}});
    EXPECT_EQ(c, 42);
    EXPECT_THROW(w.write(43, 1, 1, "x", 1), tactile::InvalidInput);
    w.write(c, 5, 4, "abc", 3, 99u);
    w.write_metadata(Metadata{"session", {{"operator", "lab"}, {"sensor", "left"}}});
    w.write(c, 6, 6, "def", 3);
  }
  Reader r(path);
  std::vector<Metadata> md;
  std::vector<uint32_t> seqs;
  RecordVisitor v;
  v.on_metadata = [&](const Metadata& m) { md.push_back(m); };
  v.on_message = [&](const Channel&, const MessageView& m) { seqs.push_back(m.sequence); };
  r.read_sequential(v);
  ASSERT_EQ(md.size(), 1u);
  EXPECT_EQ(md[0].metadata.at("operator"), "lab");
  EXPECT_EQ(seqs, (std::vector<uint32_t>{99, 1}));
  EXPECT_EQ(r.summary().metadata_indexes.size(), 1u);
  EXPECT_EQ(r.summary().statistics->metadata_count, 1u);
  EXPECT_TRUE(doctor(path).ok);
}

TEST(McapWriter, ConcurrentWritersLoseNothing) {
  std::string path = tmp_path("threads.mcap");
  constexpr int kPerThread = 2000;
  {
    WriterOptions opt;
    opt.chunk_size = 10000;
    Writer w(path, opt);
    uint16_t a = w.add_channel(0, "/a", "cdr");
    uint16_t b = w.add_channel(0, "/b", "cdr");
    auto run = [&](uint16_t ch) {
      for (int i = 0; i < kPerThread; ++i) {
        std::string d = std::to_string(ch) + ":" + std::to_string(i);
        w.write(ch, static_cast<uint64_t>(i), 0, d.data(), d.size());
      }
    };
    std::thread t1(run, a), t2(run, b);
    t1.join();
    t2.join();
  }
  Reader r(path);
  std::map<uint16_t, std::vector<std::string>> per;
  RecordVisitor v;
  v.on_message = [&](const Channel& c, const MessageView& m) { per[c.id].emplace_back(m.bytes()); };
  r.read_sequential(v);
  for (uint16_t ch : {1, 2}) {
    ASSERT_EQ(per[ch].size(), static_cast<size_t>(kPerThread));
    for (int i = 0; i < kPerThread; ++i) EXPECT_EQ(per[ch][i], std::to_string(ch) + ":" + std::to_string(i));
  }
  EXPECT_TRUE(doctor(path).ok);
}

TEST(McapWriter, LargeMessagesGetTheirOwnChunks) {
  std::string path = tmp_path("large.mcap");
  std::vector<std::string> payloads;
  {
    WriterOptions opt;
    opt.chunk_size = 1 << 16;
    Writer w(path, opt);
    uint16_t c = w.add_channel(0, "/img", "cdr");
    for (int i = 0; i < 5; ++i) {
      std::string d(300000 + i, static_cast<char>('a' + i));
      payloads.push_back(d);
      w.write(c, static_cast<uint64_t>(i), 0, d.data(), d.size());
    }
  }
  Reader r(path);
  std::vector<std::string> got;
  r.read_indexed([&](const Channel&, const MessageView& m) { got.emplace_back(m.bytes()); });
  EXPECT_EQ(got, payloads);
  EXPECT_EQ(r.summary().statistics->chunk_count, 5u);
}

TEST(McapRollingWriter, SplitsByDurationAndEveryFileIsComplete) {
  std::string base = tmp_path("split.mcap");
  std::vector<std::string> files;
  {
    WriterOptions opt;
    SplitOptions split;
    split.max_duration_ns = 1'000'000'000;  // 1 s of log time per file
    RollingWriter w(base, opt, split);
    uint16_t s = w.add_schema(Schema{0, "std_msgs/msg/Header", "ros2msg", header_schema()});
    uint16_t c = w.add_channel(Channel{0, s, "/h", "cdr", {}});
    for (int i = 0; i < 35; ++i) {  // 3.4 s at 10 Hz
      auto d = header_cdr(i, 0, "f");
      w.write(c, static_cast<uint64_t>(i) * 100'000'000ull, 0, d.data(), d.size());
    }
    w.close();
    files = w.files();
    EXPECT_EQ(w.stats().messages, 35u);
  }
  ASSERT_EQ(files.size(), 4u);
  EXPECT_EQ(files[0], RollingWriter::split_name(base, 0));
  EXPECT_NE(files[1].find("split_1.mcap"), std::string::npos);
  uint64_t total = 0;
  for (const auto& f : files) {
    Reader r(f);
    const Summary& s = r.summary();
    EXPECT_EQ(s.schemas.size(), 1u) << f;
    EXPECT_EQ(s.channels.size(), 1u) << f;
    total += s.statistics->message_count;
    EXPECT_TRUE(doctor(f).ok) << f;
  }
  EXPECT_EQ(total, 35u);
}

TEST(McapRollingWriter, SplitsBySize) {
  std::string base = tmp_path("splitsize.mcap");
  WriterOptions opt;
  opt.compression = Compression::None;
  opt.chunk_size = 20000;
  opt.background = false;  // file size known after each chunk, so the split point is deterministic
  SplitOptions split;
  split.max_bytes = 50000;
  RollingWriter w(base, opt, split);
  uint16_t c = w.add_channel(Channel{0, 0, "/blob", "cdr", {}});
  std::string d(10000, 'x');
  for (int i = 0; i < 30; ++i) w.write(c, static_cast<uint64_t>(i), 0, d.data(), d.size());
  w.close();
  EXPECT_GE(w.files().size(), 4u);
  uint64_t total = 0;
  for (const auto& f : w.files()) {
    Reader r(f);
    total += r.summary().statistics->message_count;
    EXPECT_LT(r.file_size(), 50000u + 2 * 20000u + 1000u) << f;
  }
  EXPECT_EQ(total, 30u);
}
