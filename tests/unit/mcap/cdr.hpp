#pragma once
// A minimal hand-written CDR (XCDR1, little-endian) encoder for the tests, and ros2msg schema texts, so the
// tests can make ROS 2 payloads without any DDS library and compare what independent decoders read.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace tactile::mcap::test {

class CdrWriter {
 public:
  CdrWriter() : buf_{0x00, 0x01, 0x00, 0x00} {}  // encapsulation: CDR little-endian, options 0
  void align(size_t n) {
    while ((buf_.size() - 4) % n != 0) buf_.push_back(0);  // alignment counts from after the header
  }
  template <typename T>
  void put(T v) {
    align(sizeof(T));
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    buf_.insert(buf_.end(), b, b + sizeof(T));
  }
  void str(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    buf_.insert(buf_.end(), s.begin(), s.end());
    buf_.push_back(0);
  }
  void bytes(const std::vector<uint8_t>& b) {
    put<uint32_t>(static_cast<uint32_t>(b.size()));
    buf_.insert(buf_.end(), b.begin(), b.end());
  }
  template <typename T>
  void seq(const std::vector<T>& v) {
    put<uint32_t>(static_cast<uint32_t>(v.size()));
    for (const T& x : v) put<T>(x);
  }
  const std::vector<uint8_t>& data() const { return buf_; }

 private:
  std::vector<uint8_t> buf_;
};

/// prefix + number (a plain `"x" + std::to_string(n)` draws a false -Wrestrict from GCC 12, PR 105651).
inline std::string cat(const char* prefix, long long n) {
  std::string s = prefix;
  s += std::to_string(n);
  return s;
}

inline const char* kSeparator = "================================================================================\n";

inline std::string time_msg() { return "int32 sec\nuint32 nanosec\n"; }
inline std::string header_msg() { return "builtin_interfaces/Time stamp\nstring frame_id\n"; }

/// std_msgs/msg/Header with its dependency, as `ros2 bag` writes ros2msg schemas.
inline std::string header_schema() { return header_msg() + kSeparator + "MSG: builtin_interfaces/Time\n" + time_msg(); }

inline std::string image_schema() {
  return std::string(
             "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
             "uint32 step\nuint8[] data\n") +
         kSeparator + "MSG: std_msgs/Header\n" + header_msg() + kSeparator + "MSG: builtin_interfaces/Time\n" +
         time_msg();
}

/// A made-up type exercising alignment: bool, int64, float64, float32[], string[].
inline std::string mixed_schema() { return "bool flag\nint64 big\nfloat64 x\nfloat32[] values\nstring[] names\n"; }

inline std::vector<uint8_t> header_cdr(int32_t sec, uint32_t nsec, const std::string& frame) {
  CdrWriter w;
  w.put<int32_t>(sec);
  w.put<uint32_t>(nsec);
  w.str(frame);
  return w.data();
}

inline std::vector<uint8_t> image_cdr(int32_t sec, uint32_t nsec, const std::string& frame, uint32_t height,
                                      uint32_t width, const std::string& encoding, const std::vector<uint8_t>& pixels) {
  CdrWriter w;
  w.put<int32_t>(sec);
  w.put<uint32_t>(nsec);
  w.str(frame);
  w.put<uint32_t>(height);
  w.put<uint32_t>(width);
  w.str(encoding);
  w.put<uint8_t>(0);
  w.put<uint32_t>(width);
  w.bytes(pixels);
  return w.data();
}

inline std::vector<uint8_t> mixed_cdr(bool flag, int64_t big, double x, const std::vector<float>& values,
                                      const std::vector<std::string>& names) {
  CdrWriter w;
  w.put<uint8_t>(flag ? 1 : 0);
  w.put<int64_t>(big);
  w.put<double>(x);
  w.seq<float>(values);
  w.put<uint32_t>(static_cast<uint32_t>(names.size()));
  for (const auto& n : names) w.str(n);
  return w.data();
}

}  // namespace tactile::mcap::test
