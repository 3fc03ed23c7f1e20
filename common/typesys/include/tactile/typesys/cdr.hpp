#pragma once
// Dynamic CDR: bytes of a serialized sample <-> a Value tree, for any StructType.
//
// Encoding: a 4-byte encapsulation header, then the body. Supported headers:
//   00 01 oo oo  CDR little endian (XCDR1, what Fast DDS 2.9 and Cyclone DDS 0.10 send for final types)
//   00 00 oo oo  CDR big endian (XCDR1)
//   00 07 / 00 06  PLAIN_CDR2 little / big endian (XCDR2 final types: 8-byte values aligned to 4, and a
//                  DHEADER, the uint32 byte length of the rest, before every array or sequence of strings
//                  or structs)
// The options bytes (oo oo) are ignored on input except their low two bits, which XTypes uses for the
// number of padding bytes at the end (Cyclone pads to a multiple of 4); 00 00 is written.
// Body rules: primitives aligned to their size (max 8 in XCDR1, 4 in XCDR2) relative to the first body
// byte; bool one byte 0/1; string = uint32 length including the NUL, the bytes, the NUL; sequence =
// uint32 count then the elements; arrays have no count; structs are their members in order.
//
// Decoding never trusts the input: truncated data, a count or length larger than the bytes left, a
// missing string NUL, a bool that is not 0/1, a bound exceeded or unexpected trailing bytes throw
// tactile::InvalidInput naming the type, the field path (e.g. "header.frame_id", "counters[3].value")
// and the byte offset. Counts are checked against the bytes left before anything is allocated, so the
// memory a decoded value takes is bounded by the input size (at most sizeof(Value) = 40 bytes per input
// byte, the worst case being a sequence of bools; sequences of uint8/octet/char take one byte per byte).
// The functions are reentrant; a StructType may be used from many threads at once.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "tactile/typesys/types.hpp"
#include "tactile/typesys/value.hpp"

namespace tactile::typesys {

enum class Endian : std::uint8_t { kLittle, kBig };
enum class CdrVersion : std::uint8_t { kXcdr1, kXcdr2 };

struct DecodeOptions {
  /// Accept bytes after the end of the struct beyond the (at most 3) padding bytes.
  bool allow_trailing_bytes = false;
};

struct EncodeOptions {
  Endian endian = Endian::kLittle;
  CdrVersion version = CdrVersion::kXcdr1;
};

/// Decodes a whole serialized sample, encapsulation header included.
Value decode_cdr(const StructType& type, std::span<const std::uint8_t> bytes, const DecodeOptions& options = {});

/// Encodes a value of the type, encapsulation header included. Throws InvalidInput naming the field path
/// when the value does not match the type (missing members, wrong kinds, integers out of range for their
/// IDL width, array lengths that differ from N, bounds exceeded).
std::vector<std::uint8_t> encode_cdr(const StructType& type, const Value& value, const EncodeOptions& options = {});

/// Checks bytes without building a value (same checks as decode_cdr, no allocation per element).
void validate_cdr(const StructType& type, std::span<const std::uint8_t> bytes, const DecodeOptions& options = {});

/// The smallest body size a value of this type can have (every sequence empty, every string empty),
/// ignoring alignment padding; useful to bound element counts.
std::size_t min_body_size(const StructType& type);

}  // namespace tactile::typesys
