#include "tactile/typesys/registry.hpp"

#include <gtest/gtest.h>

#include "tactile/core/error.hpp"
#include "tactile/idl/embedded.hpp"
#include "tactile/typesys/names.hpp"

using namespace tactile::typesys;

namespace {

TypeRegistry parse(const std::string& text, const std::string& path = "test_msgs/msg/T.idl") {
  return TypeRegistry::from_idl({{path, text}});
}

std::string parse_error(const std::string& text) {
  try {
    parse(text);
  } catch (const tactile::InvalidInput& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(TypesysNames, ConvertsBetweenTheThreeForms) {
  EXPECT_EQ(to_ros_name("tactile_msgs::msg::dds_::DisplacementField_"), "tactile_msgs/msg/DisplacementField");
  EXPECT_EQ(to_ros_name("tactile_msgs::msg::DisplacementField"), "tactile_msgs/msg/DisplacementField");
  EXPECT_EQ(to_ros_name("tactile_msgs/DisplacementField"), "tactile_msgs/msg/DisplacementField");
  EXPECT_EQ(to_idl_name("tactile_msgs/msg/DisplacementField"), "tactile_msgs::msg::DisplacementField");
  EXPECT_EQ(to_idl_name("tactile_msgs::msg::dds_::DisplacementField_"), "tactile_msgs::msg::DisplacementField");
  EXPECT_EQ(to_dds_name("tactile_msgs/msg/DisplacementField"), "tactile_msgs::msg::dds_::DisplacementField_");
  EXPECT_EQ(to_dds_name("builtin_interfaces::msg::Time"), "builtin_interfaces::msg::dds_::Time_");
  EXPECT_EQ(to_dds_name("::std_msgs::msg::Header"), "std_msgs::msg::dds_::Header_");
  EXPECT_EQ(name_form("a/msg/B"), NameForm::kRos);
  EXPECT_EQ(name_form("a::msg::B"), NameForm::kIdl);
  EXPECT_EQ(name_form("a::msg::dds_::B_"), NameForm::kDds);
}

TEST(TypesysNames, RejectsMalformedNames) {
  for (const char* bad : {"", "Foo", "a//b", "a/msg/", "a::msg::dds_::B", "a/msg::B", "1a/msg/B", "a/m-sg/B",
                          "a::msg::dds_::_", "a:::b"}) {
    EXPECT_FALSE(name_form(bad).has_value()) << bad;
    EXPECT_THROW(to_ros_name(bad), tactile::InvalidInput) << bad;
  }
}

TEST(TypesysRegistry, BuiltinHoldsEveryEmbeddedType) {
  const TypeRegistry& reg = TypeRegistry::builtin();
  // Every embedded file defines one struct named after the file.
  ASSERT_FALSE(tactile::idl::embedded_files().empty());
  for (const auto& f : tactile::idl::embedded_files()) {
    std::string ros(f.path);
    ros = ros.substr(0, ros.size() - 4);  // drop .idl
    const StructType* t = reg.find(ros);
    ASSERT_NE(t, nullptr) << ros;
    EXPECT_EQ(t->ros_name(), ros);
    EXPECT_EQ(reg.find(t->idl_name()), t);
    EXPECT_EQ(reg.find(t->dds_name()), t);
    EXPECT_EQ(reg.find(t->msg_name()), t);
    EXPECT_FALSE(t->members().empty());
  }
  EXPECT_EQ(reg.types().size(), tactile::idl::embedded_files().size());
  EXPECT_EQ(reg.find("tactile_msgs/msg/NoSuchType"), nullptr);
  EXPECT_EQ(reg.find("not a name"), nullptr);
  EXPECT_THROW(reg.at("tactile_msgs/msg/NoSuchType"), tactile::InvalidInput);
}

TEST(TypesysRegistry, DisplacementFieldShape) {
  const StructType& t = TypeRegistry::builtin().at("tactile_msgs::msg::dds_::DisplacementField_");
  EXPECT_EQ(t.idl_name(), "tactile_msgs::msg::DisplacementField");
  EXPECT_EQ(t.dds_name(), "tactile_msgs::msg::dds_::DisplacementField_");
  const Member* header = t.find("header");
  ASSERT_NE(header, nullptr);
  EXPECT_EQ(header->element.kind, ElementType::Kind::kStruct);
  EXPECT_EQ(header->element.struct_type->ros_name(), "std_msgs/msg/Header");
  EXPECT_EQ(header->origin, "tactile_msgs/msg/DisplacementField.idl:9");
  const Member* dx = t.find("dx");
  ASSERT_NE(dx, nullptr);
  EXPECT_EQ(dx->collection, Collection::kSequence);
  EXPECT_EQ(dx->element.primitive, Primitive::kFloat32);
  EXPECT_EQ(dx->msg_type(), "float32[]");
  EXPECT_EQ(t.find("frame_index")->element.primitive, Primitive::kUInt64);
  const StructType& ev = TypeRegistry::builtin().at("tactile_msgs/msg/ContactEvent");
  EXPECT_EQ(ev.find("probabilities")->collection, Collection::kArray);
  EXPECT_EQ(ev.find("probabilities")->length, 7u);
  EXPECT_EQ(ev.find("probabilities")->msg_type(), "float32[7]");
  EXPECT_EQ(ev.find("window_start")->msg_type(), "builtin_interfaces/Time");
  std::vector<std::string> deps;
  for (auto* d : t.all_dependencies()) deps.push_back(d->ros_name());
  EXPECT_EQ(deps, (std::vector<std::string>{"builtin_interfaces/msg/Time", "std_msgs/msg/Header"}));
}

TEST(TypesysParser, AcceptsTheSubset) {
  const TypeRegistry reg = TypeRegistry::from_idl({
      {"a/msg/Inner.idl", "module a { module msg { struct Inner { long x; }; }; };\n"},
      {"a/msg/T.idl",
       "#ifndef GUARD\n#define GUARD\n#include \"a/msg/Inner.idl\"\n#pragma once\n"
       "module a {\n module msg {\n  typedef float f7[7];\n"
       "  @verbatim (language=\"comment\", text=\"hello\")\n"
       "  @final struct T {\n"
       "   unsigned long long u; long long i; unsigned short us; short s; octet o; char c; boolean b; double d;\n"
       "   string<8> bounded; sequence<Inner, 3> inners; Inner one; ::a::msg::Inner two; msg::Inner three;\n"
       "   f7 seven; @default (value=0) int8 a, b2[2];\n"
       "  };\n };\n};\n#endif\n"},
  });
  const StructType& t = reg.at("a/msg/T");
  ASSERT_EQ(t.members().size(), 16u);
  EXPECT_EQ(t.find("u")->element.primitive, Primitive::kUInt64);
  EXPECT_EQ(t.find("i")->element.primitive, Primitive::kInt64);
  EXPECT_EQ(t.find("us")->element.primitive, Primitive::kUInt16);
  EXPECT_EQ(t.find("s")->element.primitive, Primitive::kInt16);
  EXPECT_EQ(t.find("bounded")->msg_type(), "string<=8");
  EXPECT_EQ(t.find("inners")->msg_type(), "a/Inner[<=3]");
  EXPECT_EQ(t.find("inners")->idl_type(), "sequence<a::msg::Inner, 3>");
  EXPECT_EQ(t.find("two")->element.struct_type, t.find("one")->element.struct_type);
  EXPECT_EQ(t.find("three")->element.struct_type, t.find("one")->element.struct_type);
  EXPECT_EQ(t.find("seven")->msg_type(), "float32[7]");
  EXPECT_EQ(t.find("b2")->msg_type(), "int8[2]");
  EXPECT_EQ(t.find("o")->msg_type(), "byte");
  EXPECT_EQ(t.find("b")->msg_type(), "bool");
  EXPECT_EQ(t.find("d")->msg_type(), "float64");
}

TEST(TypesysParser, RejectsWhatIsOutsideTheSubsetWithFileAndLine) {
  struct Case {
    const char* idl;
    const char* expect;
  };
  const Case cases[] = {
      {"module m {\n struct T {\n  @key long id;\n }; };", "T.idl:3: annotation @key"},
      {"module m {\n @appendable struct T { long x; }; };", "T.idl:2: annotation @appendable"},
      {"module m {\n @extensibility(MUTABLE)\n struct T { long x; }; };", "T.idl:2: @extensibility(MUTABLE)"},
      {"module m {\n struct T {\n  @optional long x; }; };", "T.idl:3: annotation @optional"},
      {"module m {\n union U switch (long) { case 1: long x; }; };", "T.idl:2: 'union'"},
      {"module m {\n enum E { A, B }; };", "T.idl:2: 'enum'"},
      {"module m {\n const long X = 3; };", "T.idl:2: 'const'"},
      {"module m { struct T {\n wstring w; }; };", "T.idl:2: type 'wstring'"},
      {"module m { struct T {\n map<long, long> w; }; };", "T.idl:2: type 'map'"},
      {"module m { struct T {\n long double w; }; };", "T.idl:2: long double"},
      {"module m { struct T {\n sequence<sequence<long>> w; }; };", "T.idl:2: sequence of sequences"},
      {"module m { struct T {\n long w[2][3]; }; };", "T.idl:2: multi-dimensional"},
      {"module m { struct T {\n sequence<long> w[2]; }; };", "T.idl:2: array of sequences"},
      {"module m { struct T {\n Unknown u; }; };", "T.idl:2: unknown type 'Unknown'"},
      {"module m { struct T {\n T self; }; };", "T.idl:2: unknown type 'T'"},
      {"module m { struct T { long x; };\n struct T { long y; }; };", "T.idl:2: struct m::T is defined twice"},
      {"module m { struct T {\n long x;\n long x; }; };", "T.idl:3: member 'x' declared twice"},
      {"module m { struct T {\n long x[N]; }; };", "T.idl:2: expected an array length"},
      {"module m { struct T {\n long x[0]; }; };", "T.idl:2: an array length must be positive"},
      {"#include \"missing.idl\"\n", "T.idl:1: included file 'missing.idl'"},
      {"#define X 1\n#if X\n#endif\n", "T.idl:2: unsupported preprocessor directive"},
      {"module m { struct T : Base { long x; }; };", "T.idl:1: struct inheritance"},
      {"module m {\n struct T { long x; };\n", "missing '}' closing module m"},
      {"module m { struct T { long x }; };", "T.idl:1: expected ';'"},
      {"module m { struct T {}; };", "T.idl:1: struct m::T has no members"},
      {"/* open comment\n\n", "T.idl:1: unterminated comment"},
  };
  for (const auto& c : cases) {
    const std::string err = parse_error(c.idl);
    EXPECT_NE(err.find(c.expect), std::string::npos) << "IDL: " << c.idl << "\nerror: " << err;
    EXPECT_EQ(err.find("test_msgs/msg/T.idl"), 0u) << err;
  }
}

TEST(TypesysParser, IncludeIsResolvedRelativeToTheIncludingFile) {
  const TypeRegistry reg = TypeRegistry::from_idl({
      {"p/msg/B.idl", "#include \"A.idl\"\nmodule p { module msg { struct B { A a; }; }; };"},
      {"p/msg/A.idl", "module p { module msg { struct A { long x; }; }; };"},
  });
  EXPECT_EQ(reg.at("p/msg/B").find("a")->element.struct_type, &reg.at("p/msg/A"));
}

TEST(TypesysParser, KeepsCommentsForDocumentation) {
  const TypeRegistry reg = TypeRegistry::from_idl({{"p/msg/C.idl",
                                                    "// File header.\n"
                                                    "// Second line.\n"
                                                    "module p { module msg {\n"
                                                    "  // Above the struct.\n"
                                                    "  struct C {\n"
                                                    "    // About x,\n"
                                                    "    //   indented.\n"
                                                    "    long x;  // trailing, not kept\n"
                                                    "\n"
                                                    "    long y;\n"
                                                    "    /* block comments are not kept */\n"
                                                    "    long z;\n"
                                                    "  };\n"
                                                    "}; };\n"}});
  const StructType& c = reg.at("p/msg/C");
  EXPECT_EQ(c.comment(), (std::vector<std::string>{"File header.", "Second line.", "", "Above the struct."}));
  EXPECT_EQ(c.find("x")->comment, (std::vector<std::string>{"About x,", "  indented."}));
  EXPECT_TRUE(c.find("y")->comment.empty());
  EXPECT_TRUE(c.find("z")->comment.empty());
}

TEST(TypesysRegistry, ProjectTypesAvoidTheFastCdrStringArrayBug) {
  // Fast CDR 1.0.26 (Fast DDS 2.9) misreads the members that follow a fixed array of strings (see
  // alltypes_fastdds_test and docs/types.md). The contract must not contain one; use sequence<string>.
  for (const StructType* t : TypeRegistry::builtin().types())
    for (const Member& m : t->members())
      EXPECT_FALSE(m.collection == Collection::kArray && m.element.kind == ElementType::Kind::kString)
          << m.origin << ": " << t->ros_name() << "." << m.name
          << " is an array of strings, which Fast DDS 2.9 subscribers misread; use sequence<string>";
}
