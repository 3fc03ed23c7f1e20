#include "tactile/mcap/writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

#include "bytes.hpp"
#include "tactile/core/log.hpp"
#include "tactile/core/time.hpp"
#include "tactile/mcap/compression.hpp"
#include "tactile/mcap/crc32.hpp"

namespace tactile::mcap {

using detail::ByteWriter;

namespace {

constexpr uint64_t kNoTime = std::numeric_limits<uint64_t>::max();

/// A chunk being filled, or waiting to be compressed.
struct ChunkBuild {
  std::vector<uint8_t> records;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> index;
  uint64_t start = kNoTime;
  uint64_t end = 0;
  int64_t opened_ns = 0;
  bool empty() const { return records.empty(); }
};

/// Work for the writing thread: a chunk, or a ready-made record that goes outside chunks.
struct Job {
  ChunkBuild chunk;
  std::vector<uint8_t> raw;
  std::string metadata_name;  // for a Metadata record in raw
  bool is_chunk = true;
  ChunkIndex done_index;  // filled by process()
};

}  // namespace

struct Writer::Impl {
  WriterOptions opt;
  std::string path;
  int fd = -1;

  mutable std::mutex mu;
  std::condition_variable cv_work;  // writer thread: a job or stop
  std::condition_variable cv_done;  // producers: space in the queue, or idle
  std::deque<Job> queue;
  bool busy = false;
  bool stop = false;
  bool closed = false;
  std::exception_ptr error;
  std::thread thread;

  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::map<uint16_t, uint32_t> next_sequence;
  std::map<uint16_t, uint64_t> channel_counts;
  uint64_t message_start = kNoTime;
  uint64_t message_end = 0;
  uint32_t metadata_count = 0;
  ChunkBuild cur;
  std::vector<std::vector<uint8_t>> pool;
  WriterStats st;

  // Owned by whoever writes to the file (the writer thread, or the caller under mu without one).
  uint64_t offset = 0;
  std::atomic<uint64_t> offset_pub{0};  // offset, for stats() from other threads
  uint32_t data_crc = 0;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  std::vector<uint8_t> compressed;
  std::vector<uint8_t> scratch;

  void write_bytes(const uint8_t* p, size_t n, bool in_data_section = true) {
    int64_t t0 = monotonic_ns();
    if (in_data_section) data_crc = crc32(p, n, data_crc);
    size_t done = 0;
    while (done < n) {
      ssize_t w = ::write(fd, p + done, n - done);
      if (w < 0) {
        if (errno == EINTR) continue;
        throw IoError("cannot write " + path + " at offset " + std::to_string(offset + done) + ": " +
                      std::strerror(errno));
      }
      done += static_cast<size_t>(w);
    }
    offset += n;
    offset_pub.store(offset, std::memory_order_relaxed);
    int64_t dt = monotonic_ns() - t0;
    std::lock_guard lock(stats_mu);
    st_write_ns += dt;
  }
  std::mutex stats_mu;  // the few counters the writing side updates while mu is not held
  int64_t st_write_ns = 0;
  int64_t st_compress_ns = 0;

  void sync() {
    if (opt.sync == SyncMode::Disk && ::fdatasync(fd) != 0) {
      throw IoError("fdatasync failed on " + path + ": " + std::strerror(errno));
    }
  }

  /// Compresses and writes one job: by the writer thread without mu, or by the caller with mu held
  /// (no thread), so that only one party ever writes the file. Shared state is updated by finish().
  void process(Job& job) {
    if (!job.is_chunk) {
      uint64_t at = offset;
      write_bytes(job.raw.data(), job.raw.size());
      metadata_indexes.push_back({at, job.raw.size(), job.metadata_name});
      sync();
      return;
    }
    ChunkBuild& c = job.chunk;
    int64_t t0 = monotonic_ns();
    uint32_t crc = crc32(c.records.data(), c.records.size());
    compress(opt.compression, opt.compression_level, c.records.data(), c.records.size(), compressed);
    int64_t t1 = monotonic_ns();
    {
      std::lock_guard lock(stats_mu);
      st_compress_ns += t1 - t0;
    }
    std::string_view comp = compression_name(opt.compression);
    scratch.clear();
    ByteWriter w(scratch);
    w.u8(static_cast<uint8_t>(Opcode::Chunk));
    w.u64(8 + 8 + 8 + 4 + 4 + comp.size() + 8 + compressed.size());
    bool has_messages = c.start != kNoTime;
    w.u64(has_messages ? c.start : 0);
    w.u64(has_messages ? c.end : 0);
    w.u64(c.records.size());
    w.u32(crc);
    w.str(comp);
    w.u64(compressed.size());
    ChunkIndex ci;
    ci.chunk_start_offset = offset;
    ci.message_start_time = has_messages ? c.start : 0;
    ci.message_end_time = has_messages ? c.end : 0;
    ci.compression = std::string(comp);
    ci.compressed_size = compressed.size();
    ci.uncompressed_size = c.records.size();
    write_bytes(scratch.data(), scratch.size());
    write_bytes(compressed.data(), compressed.size());
    ci.chunk_length = offset - ci.chunk_start_offset;
    scratch.clear();
    uint64_t index_start = offset;
    for (auto& [channel, entries] : c.index) {
      ci.message_index_offsets[channel] = index_start + scratch.size();
      MessageIndex mi;
      mi.channel_id = channel;
      mi.records = std::move(entries);
      encode(w, mi);
    }
    write_bytes(scratch.data(), scratch.size());
    ci.message_index_length = scratch.size();
    sync();
    job.done_index = std::move(ci);
  }

  /// After process(), with mu held.
  void finish(Job& job) {
    if (!job.is_chunk) return;
    st.chunks++;
    st.uncompressed_bytes += job.done_index.uncompressed_size;
    st.compressed_bytes += job.done_index.compressed_size;
    chunk_indexes.push_back(std::move(job.done_index));
    job.chunk.records.clear();
    if (pool.size() < 4) pool.push_back(std::move(job.chunk.records));
  }

  void run() {
    std::unique_lock lock(mu);
    while (true) {
      if (queue.empty()) {
        if (stop) return;
        // Time-based close of the open chunk, even when no message comes to trigger it.
        if (opt.chunk_max_duration_ns > 0 && !cur.empty() &&
            monotonic_ns() - cur.opened_ns >= opt.chunk_max_duration_ns) {
          seal_locked();
          continue;
        }
        int64_t wait_ns = 100'000'000;
        if (opt.chunk_max_duration_ns > 0 && !cur.empty()) {
          wait_ns = std::clamp<int64_t>(cur.opened_ns + opt.chunk_max_duration_ns - monotonic_ns(), 1'000'000, wait_ns);
        }
        cv_work.wait_for(lock, std::chrono::nanoseconds(wait_ns));
        continue;
      }
      Job job = std::move(queue.front());
      queue.pop_front();
      busy = true;
      lock.unlock();
      try {
        process(job);
      } catch (...) {
        lock.lock();
        if (!error) error = std::current_exception();
        busy = false;
        queue.clear();
        cv_done.notify_all();
        return;
      }
      lock.lock();
      finish(job);
      busy = false;
      cv_done.notify_all();
    }
  }

  void check_error_locked() const {
    if (error) std::rethrow_exception(error);
  }

  /// Moves the open chunk to the queue (or writes it now without a thread). mu held.
  void seal_locked() {
    if (cur.empty()) return;
    Job job;
    job.chunk = std::move(cur);
    cur = ChunkBuild{};
    if (!pool.empty()) {
      cur.records = std::move(pool.back());
      pool.pop_back();
    } else {
      cur.records.reserve(opt.chunk_size + 4096);
    }
    enqueue_locked(std::move(job));
  }

  void enqueue_locked(Job job) {
    if (!opt.background) {
      try {
        process(job);
      } catch (...) {
        if (!error) error = std::current_exception();
        throw;
      }
      finish(job);
      return;
    }
    queue.push_back(std::move(job));
    st.max_queue = std::max(st.max_queue, queue.size());
    cv_work.notify_one();
  }

  void append_to_chunk_locked(const std::vector<uint8_t>& record_bytes) {
    if (cur.empty()) cur.opened_ns = monotonic_ns();
    cur.records.insert(cur.records.end(), record_bytes.begin(), record_bytes.end());
  }

  void wait_idle(std::unique_lock<std::mutex>& lock) {
    cv_done.wait(lock, [&] { return (queue.empty() && !busy) || error; });
  }
};

Writer::Writer(const std::string& path, WriterOptions options) : impl_(std::make_unique<Impl>()) {
  auto& d = *impl_;
  d.opt = std::move(options);
  d.path = path;
  if (d.opt.chunk_size == 0) throw InvalidInput("mcap writer: chunk_size must be > 0");
  d.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (d.fd < 0) throw IoError("cannot create " + path + ": " + std::strerror(errno));
  std::vector<uint8_t> head(kMagic.begin(), kMagic.end());
  ByteWriter w(head);
  encode(w, Header{d.opt.profile, d.opt.library});
  d.write_bytes(head.data(), head.size());
  d.cur.records.reserve(d.opt.chunk_size + 4096);
  if (d.opt.background) d.thread = std::thread([&d] { d.run(); });
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception& e) {
    spdlog::error("mcap writer: closing {} failed: {}", impl_->path, e.what());
  }
  if (impl_->thread.joinable()) {
    {
      std::lock_guard lock(impl_->mu);
      impl_->stop = true;
    }
    impl_->cv_work.notify_all();
    impl_->thread.join();
  }
  if (impl_->fd >= 0) ::close(impl_->fd);
}

uint16_t Writer::add_schema(Schema schema) {
  auto& d = *impl_;
  std::unique_lock lock(d.mu);
  if (d.closed) throw InvalidInput("mcap writer: add_schema after close of " + d.path);
  if (schema.id == 0) {
    for (const auto& [id, s] : d.schemas) {
      if (s.name == schema.name && s.encoding == schema.encoding && s.data == schema.data) return id;
    }
    uint16_t id = 1;
    while (d.schemas.count(id)) {
      if (id == std::numeric_limits<uint16_t>::max()) throw InvalidInput("mcap writer: out of schema ids");
      ++id;
    }
    schema.id = id;
  } else if (auto it = d.schemas.find(schema.id); it != d.schemas.end()) {
    if (it->second == schema) return schema.id;
    throw InvalidInput("mcap writer: schema id " + std::to_string(schema.id) + " already holds '" + it->second.name +
                       "', not '" + schema.name + "'");
  }
  std::vector<uint8_t> rec;
  ByteWriter w(rec);
  encode(w, schema);
  d.append_to_chunk_locked(rec);
  d.schemas[schema.id] = schema;
  return schema.id;
}

uint16_t Writer::add_schema(std::string name, std::string encoding, std::string data) {
  return add_schema(Schema{0, std::move(name), std::move(encoding), std::move(data)});
}

uint16_t Writer::add_channel(Channel channel) {
  auto& d = *impl_;
  std::unique_lock lock(d.mu);
  if (d.closed) throw InvalidInput("mcap writer: add_channel after close of " + d.path);
  if (channel.schema_id != 0 && !d.schemas.count(channel.schema_id)) {
    throw InvalidInput("mcap writer: channel '" + channel.topic + "' refers to unknown schema id " +
                       std::to_string(channel.schema_id));
  }
  if (channel.id == 0) {
    // Channel id 0 is legal in MCAP, but some tools treat it as "none": start at 1.
    uint16_t id = 1;
    while (d.channels.count(id)) {
      if (id == std::numeric_limits<uint16_t>::max()) throw InvalidInput("mcap writer: out of channel ids");
      ++id;
    }
    channel.id = id;
  } else if (auto it = d.channels.find(channel.id); it != d.channels.end()) {
    if (it->second == channel) return channel.id;
    throw InvalidInput("mcap writer: channel id " + std::to_string(channel.id) + " already holds '" + it->second.topic +
                       "', not '" + channel.topic + "'");
  }
  std::vector<uint8_t> rec;
  ByteWriter w(rec);
  encode(w, channel);
  d.append_to_chunk_locked(rec);
  d.channels[channel.id] = channel;
  d.channel_counts[channel.id];
  return channel.id;
}

uint16_t Writer::add_channel(uint16_t schema_id, std::string topic, std::string message_encoding, KeyValues metadata) {
  return add_channel(Channel{0, schema_id, std::move(topic), std::move(message_encoding), std::move(metadata)});
}

void Writer::write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const void* data, size_t size,
                   std::optional<uint32_t> sequence) {
  auto& d = *impl_;
  std::unique_lock lock(d.mu);
  d.check_error_locked();
  if (d.closed) throw InvalidInput("mcap writer: write after close of " + d.path);
  if (!d.channels.count(channel_id)) {
    throw InvalidInput("mcap writer: message for unknown channel id " + std::to_string(channel_id) + " in " + d.path);
  }
  uint32_t seq = sequence ? *sequence : ++d.next_sequence[channel_id];
  if (d.cur.empty()) d.cur.opened_ns = monotonic_ns();
  uint64_t at = d.cur.records.size();
  ByteWriter w(d.cur.records);
  detail::encode_message(w, channel_id, seq, log_time, publish_time, data, size);
  d.cur.index[channel_id].emplace_back(log_time, at);
  d.cur.start = std::min(d.cur.start, log_time);
  d.cur.end = std::max(d.cur.end, log_time);
  d.message_start = std::min(d.message_start, log_time);
  d.message_end = std::max(d.message_end, log_time);
  d.channel_counts[channel_id]++;
  d.st.messages++;
  d.st.message_bytes += size;
  bool full = d.cur.records.size() >= d.opt.chunk_size;
  bool old = d.opt.chunk_max_duration_ns > 0 && monotonic_ns() - d.cur.opened_ns >= d.opt.chunk_max_duration_ns;
  if (full || old) {
    d.seal_locked();
    if (d.opt.background && d.queue.size() >= d.opt.max_pending_chunks) {
      int64_t t0 = monotonic_ns();
      d.cv_done.wait(lock, [&] { return d.queue.size() < d.opt.max_pending_chunks || d.error; });
      d.st.blocked_ns += monotonic_ns() - t0;
    }
    d.check_error_locked();
  }
}

void Writer::write_metadata(const Metadata& metadata) {
  auto& d = *impl_;
  std::unique_lock lock(d.mu);
  d.check_error_locked();
  if (d.closed) throw InvalidInput("mcap writer: write_metadata after close of " + d.path);
  d.seal_locked();
  Job job;
  job.is_chunk = false;
  ByteWriter w(job.raw);
  encode(w, metadata);
  job.metadata_name = metadata.name;
  d.metadata_count++;
  d.enqueue_locked(std::move(job));
}

void Writer::flush() {
  auto& d = *impl_;
  std::unique_lock lock(d.mu);
  d.check_error_locked();
  if (d.closed) return;
  d.seal_locked();
  d.wait_idle(lock);
  d.check_error_locked();
}

void Writer::close() {
  auto& d = *impl_;
  {
    std::unique_lock lock(d.mu);
    if (d.closed) return;
    d.closed = true;
    if (!d.error) d.seal_locked();
    d.wait_idle(lock);
    d.stop = true;
  }
  d.cv_work.notify_all();
  if (d.thread.joinable()) d.thread.join();
  if (d.error) std::rethrow_exception(d.error);

  // Data End, then the summary: every group is contiguous so a Summary Offset can point at it.
  std::vector<uint8_t> buf;
  ByteWriter w(buf);
  detail::encode_data_end(w, d.data_crc);
  d.write_bytes(buf.data(), buf.size(), false);
  uint64_t summary_start = d.offset;
  buf.clear();
  std::vector<SummaryOffset> groups;
  auto group = [&](Opcode op, auto&& emit) {
    size_t before = buf.size();
    emit();
    if (buf.size() > before) groups.push_back({static_cast<uint8_t>(op), summary_start + before, buf.size() - before});
  };
  group(Opcode::Schema, [&] {
    for (const auto& [id, s] : d.schemas) encode(w, s);
  });
  group(Opcode::Channel, [&] {
    for (const auto& [id, c] : d.channels) encode(w, c);
  });
  Statistics s = statistics();
  group(Opcode::Statistics, [&] { encode(w, s); });
  group(Opcode::ChunkIndex, [&] {
    for (const auto& ci : d.chunk_indexes) encode(w, ci);
  });
  group(Opcode::MetadataIndex, [&] {
    for (const auto& mi : d.metadata_indexes) encode(w, mi);
  });
  uint64_t summary_offset_start = summary_start + buf.size();
  for (const auto& g : groups) encode(w, g);
  // The footer's CRC covers the summary, the summary offsets and the footer up to its own crc field.
  Footer f{summary_start, summary_offset_start, 0};
  size_t footer_at = buf.size();
  encode(w, f);
  uint32_t summary_crc = crc32(buf.data(), buf.size() - 4);
  for (int i = 0; i < 4; ++i) buf[buf.size() - 4 + i] = static_cast<uint8_t>(summary_crc >> (8 * i));
  (void)footer_at;
  w.bytes(kMagic.data(), kMagic.size());
  d.write_bytes(buf.data(), buf.size(), false);
  if (d.opt.sync == SyncMode::Disk && ::fsync(d.fd) != 0) {
    throw IoError("fsync failed on " + d.path + ": " + std::strerror(errno));
  }
  ::close(d.fd);
  d.fd = -1;
}

WriterStats Writer::stats() const {
  auto& d = *impl_;
  WriterStats s;
  {
    std::lock_guard lock(d.mu);
    s = d.st;
  }
  std::lock_guard lock(d.stats_mu);
  s.write_ns = d.st_write_ns;
  s.compress_ns = d.st_compress_ns;
  s.file_bytes = d.offset_pub.load(std::memory_order_relaxed);
  return s;
}

Statistics Writer::statistics() const {
  auto& d = *impl_;
  std::lock_guard lock(d.mu);
  Statistics s;
  s.message_count = d.st.messages;
  s.schema_count = static_cast<uint16_t>(d.schemas.size());
  s.channel_count = static_cast<uint32_t>(d.channels.size());
  s.metadata_count = d.metadata_count;
  s.chunk_count = static_cast<uint32_t>(d.chunk_indexes.size());
  if (d.st.messages > 0) {
    s.message_start_time = d.message_start;
    s.message_end_time = d.message_end;
  }
  s.channel_message_counts = d.channel_counts;
  return s;
}

const std::string& Writer::path() const { return impl_->path; }
const WriterOptions& Writer::options() const { return impl_->opt; }

std::vector<Schema> Writer::schemas() const {
  std::lock_guard lock(impl_->mu);
  std::vector<Schema> v;
  for (const auto& [id, s] : impl_->schemas) v.push_back(s);
  return v;
}

std::vector<Channel> Writer::channels() const {
  std::lock_guard lock(impl_->mu);
  std::vector<Channel> v;
  for (const auto& [id, c] : impl_->channels) v.push_back(c);
  return v;
}

}  // namespace tactile::mcap
