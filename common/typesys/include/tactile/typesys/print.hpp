#pragma once
// Text forms of a decoded message: YAML as `ros2 topic echo` prints it (block style, two-space
// indentation, one member per line, lists as "- item"; the caller prints the "---" separators), and JSON
// (nlohmann::json) for machine use.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "tactile/typesys/types.hpp"
#include "tactile/typesys/value.hpp"

namespace tactile::typesys {

struct TextOptions {
  /// Lists longer than this show their first max_elements items then "- '...'", and strings longer than
  /// this are cut with "..." (ros2 topic echo --truncate-length, default 128). 0: print everything
  /// (`tactile echo --full`).
  std::size_t truncate_length = 128;
  /// Print "'<sequence type: float32[], length: 900>'" instead of the elements (ros2 --no-arr).
  bool no_arrays = false;
  /// Print "'<string length: 12>'" instead of strings (ros2 --no-str).
  bool no_strings = false;
  /// Print float lists on one line as [a, b, c] (more compact, still YAML).
  bool flow_numeric_lists = false;
};

/// YAML text of a struct value; every line ends with '\n'. Floats use the shortest text that reads back
/// to the same value at their IDL width (float32 0.1 prints as 0.1), nan/inf as .nan/.inf/-.inf.
std::string to_yaml(const Value& message, const TextOptions& options = {});

struct JsonOptions {
  /// float32 members as the shortest decimal that reads back to the same float32 (0.1), rather than the
  /// exact double of the float (0.10000000149011612). Either gives the same float32 when read back.
  bool shortest_float32 = true;
};

/// JSON of a value: structs as objects in member order, lists and bytes as arrays, 64-bit integers
/// exactly; NaN and infinities become null (JSON has no representation for them).
nlohmann::ordered_json to_json(const Value& message, const JsonOptions& options = {});

/// A value of the type from JSON (as to_json writes it). Missing members take their defaults; float32
/// members are rounded to float32 (so from_json(to_json(v)) == v for decoded values); null reads as NaN;
/// unknown members, wrong kinds and out-of-range numbers throw InvalidInput naming the member path.
Value from_json(const StructType& type, const nlohmann::ordered_json& json);

}  // namespace tactile::typesys
