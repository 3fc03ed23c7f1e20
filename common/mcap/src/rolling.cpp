#include <filesystem>
#include <mutex>

#include "tactile/core/error.hpp"
#include "tactile/mcap/writer.hpp"

namespace tactile::mcap {

struct RollingWriter::Impl {
  std::string path;
  WriterOptions opt;
  SplitOptions split;
  std::mutex mu;
  std::unique_ptr<Writer> cur;
  std::vector<std::string> files;
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  WriterStats done;  // totals of closed files
  bool have_first = false;
  uint64_t first_log_time = 0;
  bool closed = false;

  bool splitting() const { return split.max_bytes > 0 || split.max_duration_ns > 0; }

  void open_next() {
    std::string name = splitting() ? split_name(path, files.size()) : path;
    cur = std::make_unique<Writer>(name, opt);
    files.push_back(name);
    for (const auto& s : schemas) cur->add_schema(s);
    for (const auto& c : channels) cur->add_channel(c);
    have_first = false;
  }

  void add_totals(const WriterStats& s) {
    done.messages += s.messages;
    done.message_bytes += s.message_bytes;
    done.chunks += s.chunks;
    done.uncompressed_bytes += s.uncompressed_bytes;
    done.compressed_bytes += s.compressed_bytes;
    done.file_bytes += s.file_bytes;
    done.compress_ns += s.compress_ns;
    done.write_ns += s.write_ns;
    done.blocked_ns += s.blocked_ns;
    done.max_queue = std::max(done.max_queue, s.max_queue);
  }

  void roll() {
    cur->close();
    add_totals(cur->stats());
    cur.reset();
    open_next();
  }
};

RollingWriter::RollingWriter(std::string path, WriterOptions options, SplitOptions split)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(path);
  impl_->opt = std::move(options);
  impl_->split = split;
  impl_->open_next();
}

RollingWriter::~RollingWriter() = default;  // the Writer's destructor closes the last file

std::string RollingWriter::split_name(const std::string& path, size_t index) {
  std::filesystem::path p(path);
  std::string ext = p.has_extension() ? p.extension().string() : ".mcap";
  return (p.parent_path() / (p.stem().string() + "_" + std::to_string(index) + ext)).string();
}

uint16_t RollingWriter::add_schema(Schema schema) {
  std::lock_guard lock(impl_->mu);
  uint16_t id = impl_->cur->add_schema(schema);
  schema.id = id;
  bool known = false;
  for (const auto& s : impl_->schemas) known = known || s.id == id;
  if (!known) impl_->schemas.push_back(schema);
  return id;
}

uint16_t RollingWriter::add_channel(Channel channel) {
  std::lock_guard lock(impl_->mu);
  uint16_t id = impl_->cur->add_channel(channel);
  channel.id = id;
  bool known = false;
  for (const auto& c : impl_->channels) known = known || c.id == id;
  if (!known) impl_->channels.push_back(channel);
  return id;
}

void RollingWriter::write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const void* data, size_t size,
                          std::optional<uint32_t> sequence) {
  auto& d = *impl_;
  std::lock_guard lock(d.mu);
  if (d.closed) throw InvalidInput("mcap rolling writer: write after close of " + d.path);
  if (d.have_first) {
    bool by_time =
        d.split.max_duration_ns > 0 && log_time >= d.first_log_time + static_cast<uint64_t>(d.split.max_duration_ns);
    bool by_size = d.split.max_bytes > 0 && d.cur->stats().file_bytes >= d.split.max_bytes;
    if (by_time || by_size) d.roll();
  }
  if (!d.have_first) {
    d.have_first = true;
    d.first_log_time = log_time;
  }
  d.cur->write(channel_id, log_time, publish_time, data, size, sequence);
}

void RollingWriter::flush() {
  std::lock_guard lock(impl_->mu);
  if (!impl_->closed) impl_->cur->flush();
}

void RollingWriter::close() {
  std::lock_guard lock(impl_->mu);
  if (impl_->closed) return;
  impl_->closed = true;
  impl_->cur->close();
  impl_->add_totals(impl_->cur->stats());
}

std::vector<std::string> RollingWriter::files() const {
  std::lock_guard lock(impl_->mu);
  return impl_->files;
}

WriterStats RollingWriter::stats() const {
  std::lock_guard lock(impl_->mu);
  if (impl_->closed) return impl_->done;
  WriterStats s = impl_->done;
  WriterStats c = impl_->cur->stats();
  WriterStats saved = impl_->done;
  impl_->add_totals(c);
  s = impl_->done;
  impl_->done = saved;
  return s;
}

}  // namespace tactile::mcap
