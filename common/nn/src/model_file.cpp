#include "tactile/nn/model_file.hpp"

#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tactile/core/error.hpp"
#include "tactile/core/events.hpp"

static_assert(std::endian::native == std::endian::little, "the model format is little-endian");

namespace tactile::nn {
namespace {

constexpr char kMagic[8] = {'T', 'A', 'C', 'T', 'M', 'O', 'D', 'L'};
constexpr char kEnd[4] = {'T', 'M', 'D', 'E'};
constexpr uint64_t kMaxBytes = uint64_t{1} << 32;  // no model of ours comes near 4 GiB

// CRC-32 (IEEE, as zlib): kept here so the inference library needs nothing but Eigen.
uint32_t crc32(const char* p, size_t n) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ static_cast<uint8_t>(p[i])) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

template <typename T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

std::string shape_str(const std::vector<int64_t>& s) {
  std::string r = "[";
  for (size_t i = 0; i < s.size(); ++i) r += (i ? "," : "") + std::to_string(s[i]);
  return r + "]";
}

}  // namespace

bool ModelSpec::is_classifier() const { return arch == "lstm" || arch == "convlstm" || arch == "cnn_lstm"; }

bool ModelSpec::flag(const std::string& key) const {
  const auto it = hyper.find(key);
  if (it == hyper.end() || it->second == 0) return false;
  if (it->second != 1)
    throw InvalidInput("model '" + arch + "': switch '" + key + "' = " + std::to_string(it->second) + " (0 or 1)");
  return true;
}

int64_t ModelSpec::optional_size(const std::string& key) const {
  const auto it = hyper.find(key);
  return it == hyper.end() || it->second == 0 ? 0 : size(key);
}

int64_t ModelSpec::size(const std::string& key) const {
  const auto it = hyper.find(key);
  if (it == hyper.end()) throw InvalidInput("model '" + arch + "': hyperparameter '" + key + "' missing");
  if (it->second <= 0 || it->second > 1'000'000)
    throw InvalidInput("model '" + arch + "': hyperparameter '" + key + "' = " + std::to_string(it->second) +
                       " out of range");
  return it->second;
}

int64_t Tensor::numel() const {
  int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

const Tensor& ModelFile::tensor(const std::string& name, const std::vector<int64_t>& shape) const {
  const auto it = tensors.find(name);
  if (it == tensors.end()) throw InvalidInput("model '" + spec.arch + "': tensor '" + name + "' missing");
  if (it->second.shape != shape)
    throw InvalidInput("model '" + spec.arch + "': tensor '" + name + "' has shape " + shape_str(it->second.shape) +
                       ", the architecture needs " + shape_str(shape));
  return it->second;
}

std::string encode_model_file(const ModelFile& m) {
  nlohmann::json j;
  j["arch"] = m.spec.arch;
  j["hyper"] = m.spec.hyper;
  const InputSpec& in = m.spec.input;
  j["input"] = {{"rows", in.rows},     {"cols", in.cols},
                {"stride", in.stride}, {"n_in", in.n_in},
                {"mean", {in.mean[0], in.mean[1]}}, {"std", {in.std[0], in.std[1]}}};
  j["classes"] = m.spec.classes;
  j["info"] = m.spec.info;
  nlohmann::json ts = nlohmann::json::array();
  std::string data;
  for (const auto& [name, t] : m.tensors) {
    if (static_cast<int64_t>(t.data.size()) != t.numel())
      throw InvalidInput("model tensor '" + name + "' has " + std::to_string(t.data.size()) + " values for shape " +
                         shape_str(t.shape));
    ts.push_back({{"name", name}, {"shape", t.shape}, {"offset", data.size() / 4}});
    data.append(reinterpret_cast<const char*>(t.data.data()), t.data.size() * 4);
  }
  j["tensors"] = ts;
  const std::string text = j.dump();
  std::string out(kMagic, 8);
  put<uint32_t>(out, kModelFormatVersion);
  put<uint32_t>(out, static_cast<uint32_t>(text.size()));
  out += text;
  put<uint64_t>(out, data.size());
  out += data;
  put<uint32_t>(out, crc32(out.data(), out.size()));
  out.append(kEnd, 4);
  return out;
}

void write_model_file(const std::filesystem::path& path, const ModelFile& model) {
  const std::string bytes = encode_model_file(model);
  std::filesystem::path tmp = path;
  tmp += ".partial";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot create model file '" + tmp.string() + "': " + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw IoError("cannot write model file '" + tmp.string() + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
}

ModelFile decode_model_file(const std::string& b, const std::string& origin) {
  auto fail = [&](const std::string& why) -> InvalidInput { return InvalidInput("model file '" + origin + "': " + why); };
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 8) != 0) throw fail("not a tactile model (magic 'TACTMODL' missing)");
  size_t pos = 8;
  auto get32 = [&](const char* what) {
    if (b.size() - pos < 4) throw fail(std::string("truncated while reading ") + what + " at byte " + std::to_string(pos));
    uint32_t v;
    std::memcpy(&v, b.data() + pos, 4);
    pos += 4;
    return v;
  };
  const uint32_t version = get32("version");
  if (version != kModelFormatVersion)
    throw fail("format version " + std::to_string(version) + " is not supported (this reader knows version " +
               std::to_string(kModelFormatVersion) + ")");
  const uint32_t text_len = get32("header length");
  if (b.size() - pos < text_len) throw fail("truncated: header needs " + std::to_string(text_len) + " bytes");
  const size_t text_pos = pos;
  pos += text_len;
  if (b.size() - pos < 8) throw fail("truncated before the tensor data size at byte " + std::to_string(pos));
  uint64_t data_len;
  std::memcpy(&data_len, b.data() + pos, 8);
  pos += 8;
  if (data_len > kMaxBytes || data_len % 4 != 0 || b.size() - pos < data_len + 8)
    throw fail("truncated or corrupt: tensor data of " + std::to_string(data_len) + " bytes at byte " +
               std::to_string(pos) + ", file has " + std::to_string(b.size()) + " bytes");
  const size_t data_pos = pos;
  pos += data_len;
  const uint32_t want = get32("checksum");
  if (crc32(b.data(), pos - 4) != want) throw fail("checksum mismatch (file corrupt)");
  if (b.size() - pos != 4 || std::memcmp(b.data() + pos, kEnd, 4) != 0) throw fail("bad end marker");

  ModelFile m;
  try {
    const auto j = nlohmann::json::parse(b.begin() + static_cast<ptrdiff_t>(text_pos),
                                         b.begin() + static_cast<ptrdiff_t>(text_pos + text_len));
    m.spec.arch = j.at("arch").get<std::string>();
    m.spec.hyper = j.at("hyper").get<std::map<std::string, int64_t>>();
    const auto& in = j.at("input");
    m.spec.input.rows = in.at("rows").get<int>();
    m.spec.input.cols = in.at("cols").get<int>();
    m.spec.input.stride = in.at("stride").get<int>();
    m.spec.input.n_in = in.at("n_in").get<int>();
    for (int c = 0; c < 2; ++c) {
      m.spec.input.mean[c] = in.at("mean").at(static_cast<size_t>(c)).get<float>();
      m.spec.input.std[c] = in.at("std").at(static_cast<size_t>(c)).get<float>();
    }
    m.spec.classes = j.at("classes").get<std::vector<std::string>>();
    m.spec.info = j.at("info").get<std::map<std::string, std::string>>();
    for (const auto& t : j.at("tensors")) {
      Tensor tensor;
      tensor.shape = t.at("shape").get<std::vector<int64_t>>();
      const auto offset = t.at("offset").get<uint64_t>();
      int64_t n = 1;
      for (auto d : tensor.shape) {
        if (d <= 0 || d > (int64_t{1} << 30)) throw fail("tensor '" + t.at("name").get<std::string>() + "' has dimension " + std::to_string(d));
        n *= d;
      }
      if (offset > data_len / 4 || static_cast<uint64_t>(n) > data_len / 4 - offset)
        throw fail("tensor '" + t.at("name").get<std::string>() + "' lies outside the tensor data");
      tensor.data.resize(static_cast<size_t>(n));
      std::memcpy(tensor.data.data(), b.data() + data_pos + offset * 4, static_cast<size_t>(n) * 4);
      for (float v : tensor.data)
        if (!std::isfinite(v)) throw fail("tensor '" + t.at("name").get<std::string>() + "' holds a non-finite value");
      m.tensors.emplace(t.at("name").get<std::string>(), std::move(tensor));
    }
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("malformed header: ") + e.what());
  }
  const InputSpec& in = m.spec.input;
  if (in.rows <= 0 || in.cols <= 0 || in.rows > 1024 || in.cols > 1024 || in.stride < 1 || in.n_in < 1)
    throw fail("input spec out of range (rows " + std::to_string(in.rows) + ", cols " + std::to_string(in.cols) +
               ", stride " + std::to_string(in.stride) + ", n_in " + std::to_string(in.n_in) + ")");
  for (int c = 0; c < 2; ++c)
    if (!(in.std[c] > 0.f) || !std::isfinite(in.std[c]) || !std::isfinite(in.mean[c]))
      throw fail("input normalisation of channel " + std::to_string(c) + " is invalid");
  return m;
}

ModelFile read_model_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open model file '" + path.string() + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return decode_model_file(ss.str(), path.string());
}

}  // namespace tactile::nn
