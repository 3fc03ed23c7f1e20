#pragma once
// Reserialization through the Fast DDS 2.9 generated code (fastddsgen PubSubTypes + Fast CDR 1.0), for the
// byte-exact tests.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tactile::typesys::test {

using Bytes = std::vector<std::uint8_t>;

struct FastCodec {
  std::string registered_name;
  // Deserializes with the generated PubSubType, serializes again with Fast CDR in the given endianness.
  std::function<Bytes(const Bytes&, bool big_endian)> reserialize;
};

template <typename T>
inline Bytes serialize_fast(const T& obj, std::size_t max_size, bool big_endian) {
  std::vector<char> buf(max_size + 16);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr ser(
      fb, big_endian ? eprosima::fastcdr::Cdr::BIG_ENDIANNESS : eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
      eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  obj.serialize(ser);
  return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(ser.getSerializedDataLength()));
}

template <typename T, typename PubSub>
FastCodec codec() {
  FastCodec c;
  c.registered_name = PubSub().getName();
  c.reserialize = [](const Bytes& in, bool big_endian) {
    PubSub pst;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(in.size()));
    std::memcpy(payload.data, in.data(), in.size());
    payload.length = static_cast<std::uint32_t>(in.size());
    T obj;
    if (!pst.deserialize(&payload, &obj)) throw std::runtime_error("Fast DDS could not deserialize");
    const std::size_t size = pst.getSerializedSizeProvider(&obj)();
    Bytes out = serialize_fast(obj, size, big_endian);
    if (!big_endian) {
      // The path a Fast DDS DataWriter takes must give the same bytes.
      eprosima::fastrtps::rtps::SerializedPayload_t again(static_cast<std::uint32_t>(size + 16));
      if (!pst.serialize(&obj, &again)) throw std::runtime_error("Fast DDS could not serialize");
      EXPECT_EQ(Bytes(again.data, again.data + again.length), out);
    }
    return out;
  };
  return c;
}

}  // namespace tactile::typesys::test
