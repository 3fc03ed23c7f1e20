// Bad input never crashes or hangs the reader: truncation at every offset, every byte flipped, random
// garbage. Every failure is a tactile::Error (InvalidInput/IoError) with a message; recover() turns
// truncated files into complete ones holding every message of every complete chunk.
#include <gtest/gtest.h>

#include <random>

#include "tactile/core/error.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/mcap/recover.hpp"
#include "util.hpp"

using namespace tactile::mcap;
using namespace tactile::mcap::test;

namespace {

/// Reads bytes every way the library can; returns the number of messages the sequential read saw, or -1
/// if it threw a tactile::Error. Anything else (std::bad_alloc, a crash) fails the test.
int read_every_way(const std::string& bytes, std::string* error = nullptr) {
  int seq = -1;
  try {
    Reader r(Source::memory(bytes, "test"));
    try {
      int n = 0;
      RecordVisitor v;
      v.on_message = [&](const Channel&, const MessageView&) { ++n; };
      r.read_sequential(v);
      seq = n;
    } catch (const tactile::Error& e) {
      if (error) *error = e.what();
    }
    try {
      if (r.has_summary()) {
        r.read_indexed([](const Channel&, const MessageView&) {});
      }
    } catch (const tactile::Error&) {
    }
  } catch (const tactile::Error& e) {
    if (error) *error = e.what();
  }
  return seq;
}

struct ChunkSpan {
  uint64_t start, end;  // [start, end) of the chunk and its message indexes
  uint64_t record_end;  // end of the chunk record alone
  uint64_t messages_before_end;
};

}  // namespace

class Truncation : public ::testing::TestWithParam<Compression> {};

TEST_P(Truncation, EveryOffsetFailsCleanlyAndRecovers) {
  WriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size = 800;
  std::string path = tmp_path("trunc_src.mcap");
  auto written = write_sample(path, opt, 40);
  std::string bytes = read_file(path);
  ASSERT_GT(bytes.size(), 2000u);

  // Where each chunk (with its indexes) ends, and how many messages are complete by then.
  std::vector<ChunkSpan> spans;
  {
    Reader r(path);
    const Summary& s = r.summary();
    uint64_t n = 0;
    for (const auto& ci : s.chunk_indexes) {
      // messages of this chunk: count entries in the indexes of the chunk via an indexed read range
      uint64_t in_chunk = 0;
      ReadOptions o;
      o.start_time = ci.message_start_time;
      o.end_time = ci.message_end_time;
      r.read_indexed([&](const Channel&, const MessageView&) { ++in_chunk; }, o);
      n += in_chunk;
      spans.push_back({ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length + ci.message_index_length,
                       ci.chunk_start_offset + ci.chunk_length, n});
    }
    ASSERT_EQ(n, written.size());
  }

  std::string out = tmp_path("trunc_out.mcap");
  for (size_t cut = 0; cut < bytes.size(); ++cut) {
    std::string t = bytes.substr(0, cut);
    std::string err;
    int n = read_every_way(t, &err);
    EXPECT_EQ(n, -1) << "a file cut at " << cut << " of " << bytes.size() << " read as complete";
    EXPECT_FALSE(err.empty()) << cut;
    // recover() writes a file each time: run it at every chunk boundary (+-1 byte) and every 29th offset.
    bool at_boundary = false;
    for (const auto& sp : spans) at_boundary = at_boundary || (cut + 1 >= sp.record_end && cut <= sp.record_end + 1);
    if (cut < 8 + 9 + 4 || (!at_boundary && cut % 29 != 0)) continue;
    std::string in = tmp_path("trunc_in.mcap");
    write_file(in, t);
    RecoverReport rep;
    try {
      rep = recover(in, out);
    } catch (const tactile::InvalidInput&) {
      EXPECT_LT(cut, 8u + 9u + 30u) << "only a cut inside the header may make recovery impossible";
      continue;
    }
    Reader rr(out);
    DoctorReport d = doctor(out);
    EXPECT_TRUE(d.ok) << "cut " << cut << ": " << (d.problems.empty() ? "" : d.problems.front());
    // Every message of every chunk whose record lies wholly before the cut survives, in order.
    uint64_t expected = 0;
    for (const auto& sp : spans) {
      if (sp.record_end <= cut) expected = sp.messages_before_end;
    }
    EXPECT_EQ(rep.messages, expected) << "cut " << cut;
    std::vector<std::string> got;
    RecordVisitor v;
    v.on_message = [&](const Channel&, const MessageView& m) { got.emplace_back(m.bytes()); };
    rr.read_sequential(v);
    ASSERT_EQ(got.size(), expected);
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], written[i].data) << "cut " << cut << " msg " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(All, Truncation, ::testing::Values(Compression::Zstd, Compression::Lz4, Compression::None),
                         compression_param_name);

class Flips : public ::testing::TestWithParam<Compression> {};

TEST_P(Flips, EveryFlippedByteIsDetectedOrHarmless) {
  WriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size = 600;
  std::string path = tmp_path("flip_src.mcap");
  auto written = write_sample(path, opt, 24);
  std::string bytes = read_file(path);
  size_t undetected_payload_changes = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (uint8_t mask : {0x01, 0x80}) {
      std::string b = bytes;
      b[i] = static_cast<char>(b[i] ^ mask);
      // Reading must either fail with a tactile::Error or give back exactly what was written: every byte
      // is covered by a CRC (chunk, data section, summary), except the footer's own fields.
      std::vector<std::string> got;
      bool failed = false;
      try {
        Reader r(Source::memory(b, "flip"));
        RecordVisitor v;
        v.on_message = [&](const Channel&, const MessageView& m) { got.emplace_back(m.bytes()); };
        r.read_sequential(v);
      } catch (const tactile::Error&) {
        failed = true;
      }
      if (!failed) {
        bool same = got.size() == written.size();
        for (size_t k = 0; same && k < got.size(); ++k) same = got[k] == written[k].data;
        if (!same) ++undetected_payload_changes;
      }
      read_every_way(b);
    }
  }
  EXPECT_EQ(undetected_payload_changes, 0u);
}

INSTANTIATE_TEST_SUITE_P(All, Flips, ::testing::Values(Compression::Zstd, Compression::Lz4, Compression::None),
                         compression_param_name);

TEST(McapRecover, SkipsACorruptChunkAndKeepsTheRest) {
  WriterOptions opt;
  opt.chunk_size = 700;
  std::string path = tmp_path("corrupt_src.mcap");
  auto written = write_sample(path, opt, 60);
  std::string bytes = read_file(path);
  Reader r(path);
  const auto& ci = r.summary().chunk_indexes.at(3);
  // Flip a byte in the middle of chunk 3's compressed records: framing intact, CRC or zstd fails.
  bytes[ci.chunk_start_offset + ci.chunk_length - 5] ^= 0x55;
  std::string in = tmp_path("corrupt_in.mcap"), out = tmp_path("corrupt_out.mcap");
  write_file(in, bytes);
  EXPECT_THROW(
      {
        Reader bad(in);
        bad.read_sequential({});
      },
      tactile::InvalidInput);
  RecoverReport rep = recover(in, out);
  EXPECT_EQ(rep.chunks_dropped, 1u);
  EXPECT_TRUE(rep.input_complete);
  EXPECT_LT(rep.messages, written.size());
  EXPECT_GT(rep.messages, written.size() - 10);
  EXPECT_TRUE(doctor(out).ok);
}

TEST(McapRecover, CompleteFileComesBackIdentical) {
  std::string path = tmp_path("complete_src.mcap"), out = tmp_path("complete_out.mcap");
  auto written = write_sample(path, WriterOptions{}, 50);
  RecoverReport rep = recover(path, out);
  EXPECT_TRUE(rep.input_complete);
  EXPECT_EQ(rep.messages, 50u);
  EXPECT_EQ(rep.schemas, 2u);
  EXPECT_EQ(rep.channels, 2u);
  Reader r(out);
  std::vector<Written> got;
  r.read_indexed([&](const Channel&, const MessageView& m) {
    got.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, std::string(m.bytes())});
  });
  ASSERT_EQ(got.size(), written.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].data, written[i].data);
    EXPECT_EQ(got[i].sequence, written[i].sequence);
    EXPECT_EQ(got[i].publish_time, written[i].publish_time);
  }
  EXPECT_EQ(r.summary().channels.at(1).metadata, (KeyValues{{"offered_qos_profiles", ""}}));
  EXPECT_THROW(recover(path, path), tactile::InvalidInput);
}

TEST(McapReader, GarbageAndNonMcapInputs) {
  std::mt19937 rng(7);
  for (int i = 0; i < 300; ++i) {
    std::string g(static_cast<size_t>(rng() % 400), '\0');
    for (auto& c : g) c = static_cast<char>(rng());
    if (i % 2 == 0 && g.size() > 8) std::copy(kMagic.begin(), kMagic.end(), g.begin());
    read_every_way(g);
  }
  EXPECT_THROW(Reader(Source::memory("hello", "h")), tactile::InvalidInput);
  EXPECT_THROW(Reader("/nonexistent/file.mcap"), tactile::IoError);
  DoctorReport d = doctor("/nonexistent/file.mcap");
  EXPECT_FALSE(d.ok);
  ASSERT_FALSE(d.problems.empty());
  EXPECT_NE(d.problems[0].find("/nonexistent/file.mcap"), std::string::npos);
}

TEST(McapReader, ErrorsNameFileAndOffset) {
  std::string path = tmp_path("named.mcap");
  write_sample(path, WriterOptions{}, 10);
  std::string bytes = read_file(path);
  std::string cut = tmp_path("named_cut.mcap");
  write_file(cut, bytes.substr(0, bytes.size() / 2));
  Reader r(cut);
  try {
    r.read_sequential({});
    FAIL() << "no error";
  } catch (const tactile::InvalidInput& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("named_cut.mcap"), std::string::npos) << m;
    EXPECT_NE(m.find("offset"), std::string::npos) << m;
    EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  }
  try {
    r.summary();
    FAIL() << "no error";
  } catch (const tactile::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("recover"), std::string::npos) << e.what();
  }
}
