// determinism-compare: compares one topic's messages in two MCAP recordings, matched by header.stamp, and
// requires the payloads identical byte for byte. Optionally (--expect FILE TOPIC) every header.stamp of a
// topic in a third recording (the camera images), from the first output on, must have a message in both runs.
// Prints the first difference (stamp, byte offset, field path and both values) and exits 1; 0 when equal.
// Reads with tactile::mcap::Reader and decodes with tactile::typesys (no MCAP or CDR code of its own).
#include <cstdint>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "tactile/core/error.hpp"
#include "tactile/mcap/reader.hpp"
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/print.hpp"
#include "tactile/typesys/registry.hpp"

namespace {

namespace ts = tactile::typesys;
using Stamp = std::pair<std::int64_t, std::uint64_t>;  // sec, nanosec

struct Topic {
  const ts::StructType* type = nullptr;
  std::map<Stamp, std::string> payloads;
};

std::string show(const Stamp& s) { return std::to_string(s.first) + "." + std::to_string(s.second); }

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// Every message of topic, by header.stamp; a repeated stamp is an error (matching would be ambiguous).
Topic read_topic(const std::string& file, const std::string& topic) {
  tactile::mcap::Reader reader(file);
  Topic out;
  reader.read_indexed([&](const tactile::mcap::Channel& ch, const tactile::mcap::MessageView& m) {
    if (ch.topic != topic) return;
    if (!out.type) {
      const auto& schemas = reader.summary().schemas;
      auto it = schemas.find(ch.schema_id);
      if (it == schemas.end()) throw tactile::InvalidInput(file + ": channel " + topic + " has no schema");
      out.type = &ts::TypeRegistry::builtin().at(it->second.name);
    }
    std::string payload(m.bytes());
    ts::Value v = ts::decode_cdr(*out.type, bytes(payload));
    Stamp s{v.at_path("header.stamp.sec").as_int(), v.at_path("header.stamp.nanosec").as_uint()};
    if (!out.payloads.emplace(s, std::move(payload)).second)
      throw tactile::InvalidInput(file + ": two messages on " + topic + " with header.stamp " + show(s));
  });
  return out;
}

// The first path where a and b differ ("" if none).
std::string first_difference(const ts::Value& a, const ts::Value& b, const std::string& path) {
  if (a == b) return "";
  if (a.kind() == ts::Value::Kind::kStruct && b.kind() == ts::Value::Kind::kStruct) {
    const auto& sa = a.as_struct();
    const auto& sb = b.as_struct();
    for (size_t i = 0; i < sa.fields.size() && i < sb.fields.size(); ++i) {
      std::string p = (path.empty() ? "" : path + ".") + sa.type->members()[i].name;
      std::string d = first_difference(sa.fields[i], sb.fields[i], p);
      if (!d.empty()) return d;
    }
  } else if (a.kind() == ts::Value::Kind::kList && b.kind() == ts::Value::Kind::kList && a.size() == b.size()) {
    for (size_t i = 0; i < a.size(); ++i) {
      std::string d = first_difference(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
  }
  return path;
}

std::string value_at(const ts::Value& v, const std::string& path) {
  try {
    const ts::Value& x = path.empty() ? v : v.at_path(path);
    if (x.is_struct()) return ts::to_json(x).dump();
    switch (x.kind()) {
      case ts::Value::Kind::kFloat: {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.9g", x.as_float());
        return buf;
      }
      case ts::Value::Kind::kInt: return std::to_string(x.as_int());
      case ts::Value::Kind::kUInt: return std::to_string(x.as_uint());
      case ts::Value::Kind::kString: return "'" + x.as_string() + "'";
      case ts::Value::Kind::kList: return "a list of " + std::to_string(x.size());
      default: return "(kind " + std::string(ts::Value::kind_name(x.kind())) + ")";
    }
  } catch (const tactile::Error& e) {
    return std::string("(") + e.what() + ")";
  }
}

int run(int argc, char** argv) {
  if (argc != 4 && !(argc == 7 && std::string(argv[4]) == "--expect")) {
    std::fprintf(stderr, "usage: %s RUN1.mcap RUN2.mcap TOPIC [--expect FILE TOPIC]\n", argv[0]);
    return 2;
  }
  const std::string f1 = argv[1], f2 = argv[2], topic = argv[3];
  const Topic a = read_topic(f1, topic);
  const Topic b = read_topic(f2, topic);
  if (a.payloads.empty()) {
    std::printf("FAIL: %s has no messages on %s\n", f1.c_str(), topic.c_str());
    return 1;
  }
  if (argc == 7) {
    // Every source message from the first output on must have an output in both runs (no frame lost on the
    // way); the source messages before it are the warm-up (the tracker's reference frames) and must be the
    // same in both runs (checked by the stamp sets below).
    const Topic src = read_topic(argv[5], argv[6]);
    for (const Topic* t : {&a, &b}) {
      const char* file = t == &a ? f1.c_str() : f2.c_str();
      if (t->payloads.empty()) {
        std::printf("FAIL: %s has no messages on %s\n", file, topic.c_str());
        return 1;
      }
      const Stamp first = t->payloads.begin()->first;
      size_t warmup = 0;
      for (const auto& [s, p] : src.payloads) {
        if (s < first) {
          ++warmup;
        } else if (!t->payloads.count(s)) {
          std::printf("FAIL: %s has no %s message for the %s message stamped %s of %s (%zu of %zu arrived): a frame "
                      "was lost on the way, or the service made none for it\n",
                      file, topic.c_str(), argv[6], show(s).c_str(), argv[5], t->payloads.size(), src.payloads.size());
          return 1;
        }
      }
      std::printf("%s: every %s message from the first %s message on has one (%zu warm-up messages before it)\n", file,
                  argv[6], topic.c_str(), warmup);
    }
  }
  // Stamps in order: the first stamp whose bytes differ is reported, then the first stamp in one run only.
  auto ia = a.payloads.begin();
  auto ib = b.payloads.begin();
  size_t same = 0;
  std::string missing;
  bool differ = false;
  while (ia != a.payloads.end() || ib != b.payloads.end()) {
    const bool only_a = ib == b.payloads.end() || (ia != a.payloads.end() && ia->first < ib->first);
    const bool only_b = !only_a && (ia == a.payloads.end() || ib->first < ia->first);
    if (only_a || only_b) {
      if (missing.empty()) {
        missing = "FAIL: " + (only_a ? f1 : f2) + " has a " + topic + " message stamped " +
                  show(only_a ? ia->first : ib->first) + " that " + (only_a ? f2 : f1) + " has not (" +
                  std::to_string(a.payloads.size()) + " vs " + std::to_string(b.payloads.size()) + " messages)";
      }
      if (only_a) ++ia; else ++ib;
      continue;
    }
    const std::string& pa = ia->second;
    const std::string& pb = ib->second;
    if (pa != pb && !differ) {
      differ = true;
      size_t off = 0;
      while (off < pa.size() && off < pb.size() && pa[off] == pb[off]) ++off;
      const ts::Value va = ts::decode_cdr(*a.type, bytes(pa));
      const ts::Value vb = ts::decode_cdr(*b.type, bytes(pb));
      const std::string path = first_difference(va, vb, "");
      std::printf(
          "FAIL: %s message stamped %s (common stamp #%zu) differs: %zu vs %zu bytes, first difference at "
          "byte %zu (0x%02x vs 0x%02x); field %s: %s in %s, %s in %s\n",
          topic.c_str(), show(ia->first).c_str(), same + 1, pa.size(), pb.size(), off,
          off < pa.size() ? static_cast<unsigned char>(pa[off]) : 0u, off < pb.size() ? static_cast<unsigned char>(pb[off]) : 0u,
          path.empty() ? "(none: the same decoded values, so an alignment padding byte differs)" : path.c_str(),
          path.empty() ? "-" : value_at(va, path).c_str(), f1.c_str(), path.empty() ? "-" : value_at(vb, path).c_str(),
          f2.c_str());
    }
    if (!differ) ++same;
    ++ia;
    ++ib;
  }
  if (!missing.empty()) std::printf("%s\n", missing.c_str());
  if (differ || !missing.empty()) return 1;
  std::printf("ok: %zu %s messages (%s), byte-identical in both runs\n", same, topic.c_str(),
              a.type->ros_name().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::printf("FAIL: %s\n", e.what());
    return 1;
  }
}
