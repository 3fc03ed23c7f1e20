#include "tactile/dataset/csv.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "tactile/core/error.hpp"

namespace tactile::dataset {
namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string read_file_maybe_gz(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (ends_with(name, ".gz")) {
    gzFile g = gzopen(name.c_str(), "rb");
    if (g == nullptr) throw IoError("cannot open '" + name + "': " + std::strerror(errno));
    std::string out;
    char buf[1 << 16];
    while (true) {
      const int n = gzread(g, buf, sizeof(buf));
      if (n < 0) {
        int err = 0;
        const std::string msg = gzerror(g, &err);
        gzclose(g);
        throw InvalidInput("'" + name + "': gzip data is corrupt (" + msg + ")");
      }
      if (n == 0) break;
      out.append(buf, static_cast<size_t>(n));
    }
    // gzread returns 0 on a stream cut short too; gzclose_r reports Z_BUF_ERROR then.
    const int rc = gzclose_r(g);
    if (rc != Z_OK) throw InvalidInput("'" + name + "': gzip stream is truncated or corrupt (zlib code " +
                                       std::to_string(rc) + ")");
    return out;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + name + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file_maybe_gz(const std::filesystem::path& path, const std::string& text) {
  const std::string name = path.string();
  if (ends_with(name, ".gz")) {
    gzFile g = gzopen(name.c_str(), "wb6");
    if (g == nullptr) throw IoError("cannot create '" + name + "': " + std::strerror(errno));
    const int n = gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
    const int rc = gzclose(g);
    if (n != static_cast<int>(text.size()) || rc != Z_OK) throw IoError("cannot write '" + name + "'");
    return;
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError("cannot create '" + name + "': " + std::strerror(errno));
  out << text;
  if (!out) throw IoError("cannot write '" + name + "'");
}

std::optional<EventClass> label_from(const std::string& s) {
  if (auto c = event_from_name(s)) return c;
  return std::nullopt;
}

}  // namespace

std::vector<Field> parse_authors_csv(const std::string& text, const std::string& origin, int rows, int cols) {
  if (rows <= 0 || cols <= 0) throw InvalidInput(origin + ": grid " + std::to_string(rows) + "x" + std::to_string(cols));
  const size_t cells = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  const char* p = text.data();
  const char* end = p + text.size();
  size_t line_no = 1;
  auto line_end = [&](const char* from) {
    const char* e = static_cast<const char*>(std::memchr(from, '\n', static_cast<size_t>(end - from)));
    return e == nullptr ? end : e;
  };
  auto bad = [&](const std::string& why) -> InvalidInput {
    return InvalidInput(origin + ":" + std::to_string(line_no) + ": " + why);
  };
  // Header: ",0,1,...,F-1"
  const char* e = line_end(p);
  std::string_view header(p, static_cast<size_t>(e - p));
  if (!header.empty() && header.back() == '\r') header.remove_suffix(1);
  if (header.empty() || header.front() != ',') throw bad("header must start with ',' (authors' layout ',0,1,...')");
  int frames = 0;
  {
    size_t pos = 1;
    while (pos <= header.size()) {
      const size_t comma = std::min(header.find(',', pos), header.size());
      int v = -1;
      const auto r = std::from_chars(header.data() + pos, header.data() + comma, v);
      if (r.ec != std::errc() || r.ptr != header.data() + comma || v != frames)
        throw bad("header column " + std::to_string(frames + 1) + " is '" +
                  std::string(header.substr(pos, comma - pos)) + "', expected " + std::to_string(frames));
      ++frames;
      pos = comma + 1;
    }
  }
  std::vector<Field> out(static_cast<size_t>(frames), Field(rows, cols));
  p = e < end ? e + 1 : end;
  size_t row = 0;
  while (p < end) {
    ++line_no;
    e = line_end(p);
    const char* le = e;
    if (le > p && le[-1] == '\r') --le;
    if (le == p) {  // blank line: only allowed at the end
      p = e < end ? e + 1 : end;
      continue;
    }
    if (row >= 2 * cells) throw bad("more than " + std::to_string(2 * cells) + " data rows for a " +
                                    std::to_string(rows) + "x" + std::to_string(cols) + " grid");
    const char* q = p;
    size_t idx = 0;
    auto r = std::from_chars(q, le, idx);
    if (r.ec != std::errc() || idx != row) throw bad("row index is not " + std::to_string(row));
    q = r.ptr;
    for (int f = 0; f < frames; ++f) {
      if (q >= le || *q != ',') throw bad("has " + std::to_string(f) + " values, expected " + std::to_string(frames));
      ++q;
      float v = 0.f;
      r = std::from_chars(q, le, v);
      if (r.ec != std::errc()) throw bad("value " + std::to_string(f) + " is not a number");
      if (!std::isfinite(v)) throw bad("value " + std::to_string(f) + " is not finite");
      q = r.ptr;
      Field& fld = out[static_cast<size_t>(f)];
      if (row < cells)
        fld.dx[row] = v;
      else
        fld.dy[row - cells] = v;
    }
    if (q != le) throw bad("has more than " + std::to_string(frames) + " values or trailing characters");
    ++row;
    p = e < end ? e + 1 : end;
  }
  if (row != 2 * cells)
    throw InvalidInput(origin + ": has " + std::to_string(row) + " data rows, a " + std::to_string(rows) + "x" +
                       std::to_string(cols) + " grid needs " + std::to_string(2 * cells) + " (file truncated?)");
  return out;
}

std::vector<Field> read_authors_csv(const std::filesystem::path& path, int rows, int cols) {
  return parse_authors_csv(read_file_maybe_gz(path), path.string(), rows, cols);
}

std::string format_authors_csv(std::span<const Field> frames) {
  if (frames.empty()) throw InvalidInput("authors' CSV: no frames to write");
  const Field& f0 = frames.front();
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].rows != f0.rows || frames[i].cols != f0.cols || frames[i].dx.size() != f0.size() ||
        frames[i].dy.size() != f0.size())
      throw InvalidInput("authors' CSV: frame " + std::to_string(i) + " differs in size from frame 0");
  std::string out;
  out.reserve(f0.size() * 2 * frames.size() * 16);
  for (size_t i = 0; i < frames.size(); ++i) {
    out += ',';
    out += std::to_string(i);
  }
  out += '\n';
  char buf[64];
  for (size_t row = 0; row < 2 * f0.size(); ++row) {
    out += std::to_string(row);
    for (const Field& f : frames) {
      const float v = row < f0.size() ? f.dx[row] : f.dy[row - f0.size()];
      const int n = std::snprintf(buf, sizeof(buf), ",%.9g", static_cast<double>(v));
      out.append(buf, static_cast<size_t>(n));
    }
    out += '\n';
  }
  return out;
}

void write_authors_csv(const std::filesystem::path& path, std::span<const Field> frames) {
  write_file_maybe_gz(path, format_authors_csv(frames));
}

std::vector<Sample> import_authors_folder(const std::filesystem::path& root, float rate_hz) {
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec))
    throw IoError("authors' CSV import: '" + root.string() + "' is not a folder");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string n = entry.path().filename().string();
    if (ends_with(n, ".csv") || ends_with(n, ".csv.gz")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Sample> out;
  out.reserve(files.size());
  for (const auto& f : files) {
    std::optional<EventClass> label;
    if (f.parent_path() != root) label = label_from(f.parent_path().filename().string());
    if (!label) {
      const std::string n = f.filename().string();
      label = label_from(n.substr(0, n.find('_')));
    }
    if (!label)
      throw InvalidInput("authors' CSV import: no class for '" + f.string() +
                         "' (expected a parent folder or a file-name prefix '<class id>_')");
    Sample s;
    s.label = *label;
    s.object = std::filesystem::relative(f, root).string();
    s.rate_hz = rate_hz;
    s.frames = read_authors_csv(f);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::filesystem::path> export_authors_folder(const std::filesystem::path& root,
                                                         std::span<const Sample> samples) {
  std::vector<std::filesystem::path> written;
  std::vector<int> counter(kNumEventClasses, 0);
  for (const auto& s : samples) {
    const int c = static_cast<int>(s.label);
    const auto dir = root / std::to_string(c);
    std::filesystem::create_directories(dir);
    const auto path = dir / (std::to_string(counter[static_cast<size_t>(c)]++) + ".csv.gz");
    write_authors_csv(path, s.frames);
    written.push_back(path);
  }
  return written;
}

}  // namespace tactile::dataset
