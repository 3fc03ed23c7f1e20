#include "tactile/mcap/recover.hpp"

#include <filesystem>
#include <map>

#include "bytes.hpp"
#include "tactile/core/log.hpp"
#include "tactile/mcap/compression.hpp"
#include "tactile/mcap/crc32.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/mcap/writer.hpp"

namespace tactile::mcap {

using detail::Cursor;

namespace {

/// One record from inside a chunk or the data section, decoded enough to be rewritten.
struct Item {
  enum Kind { SchemaItem, ChannelItem, MessageItem } kind;
  Schema schema;
  Channel channel;
  MessageView message;
};

/// Decodes a chunk's records into items (views into data); throws InvalidInput if anything is off.
void parse_chunk_records(const std::vector<uint8_t>& data, std::vector<Item>& items, const std::string& what) {
  size_t p = 0;
  while (p < data.size()) {
    if (data.size() - p < kRecordPrefix) throw InvalidInput(what + ": truncated record at byte " + std::to_string(p));
    uint8_t op = data[p];
    uint64_t len = detail::load_le(&data[p + 1], 8);
    if (len > data.size() - p - kRecordPrefix) {
      throw InvalidInput(what + ": record at byte " + std::to_string(p) + " runs past the chunk's end");
    }
    Cursor c(&data[p + kRecordPrefix], len, what);
    switch (static_cast<Opcode>(op)) {
      case Opcode::Schema:
        items.push_back({Item::SchemaItem, detail::decode_schema(c), {}, {}});
        break;
      case Opcode::Channel:
        items.push_back({Item::ChannelItem, {}, detail::decode_channel(c), {}});
        break;
      case Opcode::Message:
        items.push_back({Item::MessageItem, {}, {}, detail::decode_message(c)});
        break;
      default:
        break;
    }
    p += kRecordPrefix + len;
  }
}

}  // namespace

RecoverReport recover(const std::string& input, const std::string& output, const RecoverOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(output, ec) && fs::equivalent(input, output, ec)) {
    throw InvalidInput("recover: output " + output + " is the input file; write to another file");
  }
  auto src = Source::file(input);
  Reader reader(Source::file(input));  // checks magic and header
  RecoverReport rep;
  rep.input_bytes = src->size();
  const uint64_t size = src->size();

  uint8_t pre[kRecordPrefix];
  src->read(8, pre, sizeof pre);
  uint64_t pos = 8 + kRecordPrefix + detail::load_le(pre + 1, 8);

  std::unique_ptr<Writer> out;
  std::map<uint16_t, uint16_t> known_channels;  // id -> 1
  std::map<uint16_t, Schema> known_schemas;
  auto ensure_writer = [&](std::string_view first_compression) {
    if (out) return;
    WriterOptions wo;
    wo.profile = reader.header().profile;
    wo.library = reader.header().library.empty() ? "tactile-mcap recover" : reader.header().library + " (recovered)";
    wo.compression = options.compression ? *options.compression : compression_from_name(first_compression);
    wo.compression_level = options.compression_level;
    wo.chunk_max_duration_ns = 0;  // offline: chunks by size only
    out = std::make_unique<Writer>(output, wo);
  };
  auto apply = [&](std::vector<Item>& items) {
    for (auto& it : items) {
      switch (it.kind) {
        case Item::SchemaItem:
          if (it.schema.id == 0 || known_schemas.count(it.schema.id)) break;
          out->add_schema(it.schema);
          known_schemas[it.schema.id] = it.schema;
          rep.schemas++;
          break;
        case Item::ChannelItem:
          if (known_channels.count(it.channel.id)) break;
          if (it.channel.schema_id != 0 && !known_schemas.count(it.channel.schema_id)) {
            spdlog::warn("recover: channel {} '{}' lost its schema {}; kept without schema", it.channel.id,
                         it.channel.topic, it.channel.schema_id);
            it.channel.schema_id = 0;
          }
          out->add_channel(it.channel);
          known_channels[it.channel.id] = 1;
          rep.channels++;
          break;
        case Item::MessageItem: {
          const MessageView& m = it.message;
          if (!known_channels.count(m.channel_id)) {
            rep.messages_skipped++;
            break;
          }
          out->write(m.channel_id, m.log_time, m.publish_time, m.data, m.size, m.sequence);
          if (rep.messages == 0 || m.log_time < rep.first_log_time) rep.first_log_time = m.log_time;
          rep.last_log_time = std::max(rep.last_log_time, m.log_time);
          rep.messages++;
          break;
        }
      }
    }
  };

  std::vector<uint8_t> rec, chunk;
  while (true) {
    if (pos == size) {
      rep.stop_reason = "end of file at offset " + std::to_string(pos) + " without Data End (truncated)";
      break;
    }
    if (size - pos < kRecordPrefix) {
      rep.stop_reason = "truncated record header at offset " + std::to_string(pos);
      break;
    }
    src->read(pos, pre, sizeof pre);
    uint8_t op = pre[0];
    uint64_t len = detail::load_le(pre + 1, 8);
    if (len > size - pos - kRecordPrefix) {
      rep.stop_reason = "truncated " + opcode_name(op) + " record at offset " + std::to_string(pos) + " (declares " +
                        std::to_string(len) + " bytes, " + std::to_string(size - pos - kRecordPrefix) + " remain)";
      break;
    }
    if (op == static_cast<uint8_t>(Opcode::DataEnd) || op == static_cast<uint8_t>(Opcode::Footer)) {
      rep.input_complete = op == static_cast<uint8_t>(Opcode::DataEnd);
      rep.stop_reason = rep.input_complete ? "end of data section" : "footer without Data End";
      break;
    }
    std::string what = opcode_name(op) + " record at offset " + std::to_string(pos) + " of " + input;
    bool wanted = op == static_cast<uint8_t>(Opcode::Chunk) || op == static_cast<uint8_t>(Opcode::Schema) ||
                  op == static_cast<uint8_t>(Opcode::Channel) || op == static_cast<uint8_t>(Opcode::Message) ||
                  op == static_cast<uint8_t>(Opcode::Metadata);
    if (wanted) {
      rec.resize(len);
      src->read(pos + kRecordPrefix, rec.data(), len);
      Cursor c(rec.data(), len, what);
      std::vector<Item> items;
      try {
        switch (static_cast<Opcode>(op)) {
          case Opcode::Chunk: {
            std::string_view records;
            ChunkInfo k = detail::decode_chunk(c, records);
            if (k.uncompressed_size > detail::kMaxChunkBytes) throw InvalidInput(what + ": absurd uncompressed size");
            decompress(k.compression, reinterpret_cast<const uint8_t*>(records.data()), records.size(),
                       k.uncompressed_size, chunk, what);
            if (k.uncompressed_crc != 0 && crc32(chunk.data(), chunk.size()) != k.uncompressed_crc) {
              throw InvalidInput(what + ": chunk CRC mismatch");
            }
            parse_chunk_records(chunk, items, what);
            ensure_writer(k.compression);
            rep.chunks_kept++;
            break;
          }
          case Opcode::Schema:
            items.push_back({Item::SchemaItem, detail::decode_schema(c), {}, {}});
            break;
          case Opcode::Channel:
            items.push_back({Item::ChannelItem, {}, detail::decode_channel(c), {}});
            break;
          case Opcode::Message:
            items.push_back({Item::MessageItem, {}, {}, detail::decode_message(c)});
            break;
          case Opcode::Metadata: {
            Metadata m = detail::decode_metadata(c);
            ensure_writer("zstd");
            out->write_metadata(m);
            rep.metadata++;
            break;
          }
          default:
            break;
        }
      } catch (const InvalidInput& e) {
        spdlog::warn("recover: skipping {}", e.what());
        if (op == static_cast<uint8_t>(Opcode::Chunk)) rep.chunks_dropped++;
        items.clear();
      }
      if (!items.empty()) {
        ensure_writer("zstd");
        apply(items);
      }
    }
    pos += kRecordPrefix + len;
  }
  rep.valid_bytes = pos;
  ensure_writer("zstd");
  out->close();
  return rep;
}

DoctorReport doctor(const std::string& path) {
  DoctorReport rep;
  std::unique_ptr<Reader> reader;
  try {
    reader = std::make_unique<Reader>(path);
  } catch (const Error& e) {
    rep.problems.push_back(e.what());
    return rep;
  }
  std::map<uint16_t, uint64_t> counts;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::map<uint64_t, ChunkInfo> chunks;  // offset -> info
  std::map<uint64_t, uint64_t> record_length;
  uint64_t metadata = 0;
  bool sequential_ok = false;
  try {
    RecordVisitor v;
    v.on_schema = [&](const Schema& s) { schemas[s.id] = s; };
    v.on_channel = [&](const Channel& c) { channels[c.id] = c; };
    v.on_message = [&](const Channel& c, const MessageView&) { counts[c.id]++; };
    v.on_metadata = [&](const Metadata&) { metadata++; };
    v.on_chunk = [&](uint64_t off, const ChunkInfo& k) { chunks[off] = k; };
    v.on_record = [&](uint64_t off, uint8_t, uint64_t len) { record_length[off] = len; };
    SequentialResult r = reader->read_sequential(v);
    rep.messages = r.messages;
    rep.chunks = r.chunks;
    if (!r.data_end_found) rep.problems.push_back("no Data End record");
    if (r.data_crc_stored == 0) rep.problems.push_back("no data section CRC (Data End holds 0)");
    sequential_ok = true;
  } catch (const Error& e) {
    rep.problems.push_back(std::string("sequential read: ") + e.what());
  }
  try {
    const Summary& s = reader->summary();
    rep.has_summary = true;
    if (s.footer.summary_crc == 0) rep.problems.push_back("no summary CRC (footer holds 0)");
    if (sequential_ok) {
      if (!s.statistics) {
        rep.problems.push_back("no Statistics record in the summary");
      } else {
        const Statistics& st = *s.statistics;
        if (st.message_count != rep.messages) {
          rep.problems.push_back("statistics count " + std::to_string(st.message_count) + " messages, the file holds " +
                                 std::to_string(rep.messages));
        }
        if (st.chunk_count != rep.chunks) {
          rep.problems.push_back("statistics count " + std::to_string(st.chunk_count) + " chunks, the file holds " +
                                 std::to_string(rep.chunks));
        }
        for (const auto& [id, n] : counts) {
          auto it = st.channel_message_counts.find(id);
          uint64_t said = it == st.channel_message_counts.end() ? 0 : it->second;
          if (said != n) {
            rep.problems.push_back("statistics count " + std::to_string(said) + " messages on channel " +
                                   std::to_string(id) + ", the file holds " + std::to_string(n));
          }
        }
        if (st.metadata_count != metadata) rep.problems.push_back("statistics metadata count differs from the file");
      }
      for (const auto& [id, c] : channels) {
        auto it = s.channels.find(id);
        if (it == s.channels.end() || !(it->second == c)) {
          rep.problems.push_back("channel " + std::to_string(id) + " '" + c.topic +
                                 "' missing from the summary or different");
        }
      }
      for (const auto& [id, sc] : schemas) {
        auto it = s.schemas.find(id);
        if (it == s.schemas.end() || !(it->second == sc)) {
          rep.problems.push_back("schema " + std::to_string(id) + " '" + sc.name +
                                 "' missing from the summary or different");
        }
      }
      if (s.chunk_indexes.size() != chunks.size()) {
        rep.problems.push_back(std::to_string(s.chunk_indexes.size()) + " chunk indexes for " +
                               std::to_string(chunks.size()) + " chunks");
      }
      for (const auto& ci : s.chunk_indexes) {
        auto it = chunks.find(ci.chunk_start_offset);
        if (it == chunks.end()) {
          rep.problems.push_back("chunk index points at offset " + std::to_string(ci.chunk_start_offset) +
                                 ", where no chunk starts");
          continue;
        }
        const ChunkInfo& k = it->second;
        if (ci.chunk_length != kRecordPrefix + record_length[ci.chunk_start_offset] ||
            ci.compressed_size != k.compressed_size || ci.uncompressed_size != k.uncompressed_size ||
            ci.compression != k.compression || ci.message_start_time != k.message_start_time ||
            ci.message_end_time != k.message_end_time) {
          rep.problems.push_back("chunk index for the chunk at " + std::to_string(ci.chunk_start_offset) +
                                 " disagrees with the chunk");
        }
      }
      uint64_t indexed = 0;
      uint64_t last = 0;
      bool ordered = true;
      reader->read_indexed([&](const Channel&, const MessageView& m) {
        indexed++;
        ordered = ordered && m.log_time >= last;
        last = m.log_time;
      });
      if (indexed != rep.messages) {
        rep.problems.push_back("the indexes reach " + std::to_string(indexed) + " of " + std::to_string(rep.messages) +
                               " messages");
      }
      if (!ordered) rep.problems.push_back("indexed read is not in log-time order");
    }
  } catch (const Error& e) {
    rep.problems.push_back(std::string("summary/index: ") + e.what());
  }
  rep.ok = rep.problems.empty();
  return rep;
}

}  // namespace tactile::mcap
