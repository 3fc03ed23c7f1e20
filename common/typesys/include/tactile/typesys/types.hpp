#pragma once
// Runtime descriptions of the project's message types, built from the IDL contract (see registry.hpp).
// The model covers exactly the IDL subset the project uses: final, keyless structs whose members are
// primitives, strings, nested structs, sequences of those and one-dimensional fixed arrays of those.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tactile::typesys {

/// Primitive IDL types. IDL `char` is carried as an unsigned 8-bit value (as ROS 2 does).
enum class Primitive : std::uint8_t {
  kBool,
  kOctet,
  kChar,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat32,
  kFloat64,
};

/// Size in bytes on the wire (also the CDR alignment of the type in XCDR1).
std::size_t primitive_size(Primitive p);
/// IDL 4 spelling: "boolean", "octet", "char", "int8", "uint8", ..., "float", "double".
std::string_view idl_spelling(Primitive p);
/// ROS 2 .msg spelling: "bool", "byte", "char", "int8", "uint8", ..., "float32", "float64".
std::string_view msg_spelling(Primitive p);
bool is_signed_integer(Primitive p);
bool is_unsigned_integer(Primitive p);  ///< octet, char and uint8..uint64
bool is_floating(Primitive p);

class StructType;

/// What one element of a member is: a primitive, a string or a nested struct.
struct ElementType {
  enum class Kind : std::uint8_t { kPrimitive, kString, kStruct };
  Kind kind = Kind::kPrimitive;
  Primitive primitive = Primitive::kBool;   ///< kPrimitive only
  std::uint32_t string_bound = 0;           ///< kString only: string<N>, 0 when unbounded
  const StructType* struct_type = nullptr;  ///< kStruct only; owned by the registry

  /// IDL spelling: "float", "string<8>", "std_msgs::msg::Header".
  std::string idl_name() const;
  /// ROS 2 .msg spelling: "float32", "string<=8", "std_msgs/Header".
  std::string msg_name() const;
};

/// Whether a member holds one element, a fixed array T name[N] or a sequence<T[, bound]>.
enum class Collection : std::uint8_t { kSingle, kArray, kSequence };

/// One member of a struct.
struct Member {
  std::string name;
  ElementType element;
  Collection collection = Collection::kSingle;
  /// kArray: the length N; kSequence: the bound (0 when unbounded); kSingle: 0.
  std::uint32_t length = 0;
  /// Where it was declared, "tactile_msgs/msg/ContactEvent.idl:14".
  std::string origin;
  /// The lines of the // comment block directly above the declaration, without the "//".
  std::vector<std::string> comment;

  /// IDL spelling of the whole member type: "sequence<float>", "float[7]" (the array length is written
  /// after the type here, unlike IDL's declarator syntax).
  std::string idl_type() const;
  /// ROS 2 .msg spelling: "float32[]", "float32[7]", "uint8[<=4]", "builtin_interfaces/Time".
  std::string msg_type() const;
};

/// A struct type, e.g. tactile_msgs::msg::DisplacementField. Created and owned by a TypeRegistry.
class StructType {
 public:
  StructType(std::vector<std::string> scope, std::string name, std::string origin);

  /// Enclosing modules, outermost first: {"tactile_msgs", "msg"}.
  const std::vector<std::string>& scope() const { return scope_; }
  /// The unqualified name: "DisplacementField".
  const std::string& name() const { return name_; }
  /// IDL scoped name: "tactile_msgs::msg::DisplacementField".
  const std::string& idl_name() const { return idl_name_; }
  /// ROS 2 name: "tactile_msgs/msg/DisplacementField".
  const std::string& ros_name() const { return ros_name_; }
  /// DDS wire type name as ROS 2 registers it: "tactile_msgs::msg::dds_::DisplacementField_".
  const std::string& dds_name() const { return dds_name_; }
  /// Short name as .msg files write it in field types and `MSG:` lines: "tactile_msgs/DisplacementField".
  std::string msg_name() const;
  /// Where it was declared, "tactile_msgs/msg/DisplacementField.idl:7".
  const std::string& origin() const { return origin_; }
  /// Documentation: the // comment block at the top of its file and the one directly above the struct
  /// (separated by an empty line), without the "//".
  const std::vector<std::string>& comment() const { return comment_; }

  const std::vector<Member>& members() const { return members_; }
  /// The member of that name, or nullptr.
  const Member* find(std::string_view member) const;
  /// Index of the member of that name in members(), or members().size() if there is none.
  std::size_t index_of(std::string_view member) const;

  /// Struct types this one uses directly (members' element types), in member order, without repeats.
  std::vector<const StructType*> direct_dependencies() const;
  /// Every struct type it uses, directly or not, each once, dependencies before their users.
  std::vector<const StructType*> all_dependencies() const;

  /// Used while building the registry.
  void add_member(Member m) { members_.push_back(std::move(m)); }
  void set_comment(std::vector<std::string> lines) { comment_ = std::move(lines); }

 private:
  std::vector<std::string> scope_;
  std::string name_;
  std::string idl_name_;
  std::string ros_name_;
  std::string dds_name_;
  std::string origin_;
  std::vector<std::string> comment_;
  std::vector<Member> members_;
};

}  // namespace tactile::typesys
