// The IDL subset parser and the registry. The grammar is small enough for a hand-written recursive
// descent parser; every rejection names file:line and the construct, so a contract change that leaves
// the subset fails loudly at start-up rather than mis-decoding bytes later.
#include "tactile/typesys/registry.hpp"

#include <algorithm>
#include <cctype>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include "tactile/core/error.hpp"
#include "tactile/idl/embedded.hpp"
#include "tactile/typesys/names.hpp"

namespace tactile::typesys {
namespace {

struct Token {
  enum class Kind { kIdent, kNumber, kString, kPunct, kDirective, kEnd };
  Kind kind = Kind::kEnd;
  std::string text;
  int line = 0;
};

class Lexer {
 public:
  Lexer(const std::string& path, const std::string& text) : path_(path), text_(text) {}

  /// Comments that are alone on their line, by line number (for documentation in .msg schemas).
  const std::map<int, std::string>& comments() const { return comments_; }

  std::vector<Token> run() {
    std::vector<Token> out;
    while (true) {
      skip_space_and_comments();
      if (pos_ >= text_.size()) break;
      const char c = text_[pos_];
      const bool line_start = at_line_start();
      if (c == '#' && line_start) {
        const std::size_t end = text_.find('\n', pos_);
        std::string line = text_.substr(pos_, end == std::string::npos ? std::string::npos : end - pos_);
        out.push_back({Token::Kind::kDirective, line, line_});
        pos_ = end == std::string::npos ? text_.size() : end;
        continue;
      }
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        const std::size_t start = pos_;
        while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_'))
          ++pos_;
        out.push_back({Token::Kind::kIdent, text_.substr(start, pos_ - start), line_});
        continue;
      }
      if (std::isdigit(static_cast<unsigned char>(c))) {
        const std::size_t start = pos_;
        while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '.'))
          ++pos_;
        out.push_back({Token::Kind::kNumber, text_.substr(start, pos_ - start), line_});
        continue;
      }
      if (c == '"') {
        const int line = line_;
        std::string s;
        ++pos_;
        while (pos_ < text_.size() && text_[pos_] != '"') {
          if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) ++pos_;
          if (text_[pos_] == '\n') ++line_;
          s += text_[pos_++];
        }
        if (pos_ >= text_.size()) fail(line, "unterminated string literal");
        ++pos_;
        out.push_back({Token::Kind::kString, s, line});
        continue;
      }
      if (c == ':' && pos_ + 1 < text_.size() && text_[pos_ + 1] == ':') {
        out.push_back({Token::Kind::kPunct, "::", line_});
        pos_ += 2;
        continue;
      }
      if (std::string_view("{};<>[],()=@:-+*/|&^~%'").find(c) != std::string_view::npos) {
        out.push_back({Token::Kind::kPunct, std::string(1, c), line_});
        ++pos_;
        continue;
      }
      fail(line_, std::string("unexpected character '") + c + "'");
    }
    out.push_back({Token::Kind::kEnd, "", line_});
    return out;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) {
    throw InvalidInput(path_ + ":" + std::to_string(line) + ": " + what);
  }
  bool at_line_start() const {
    for (std::size_t i = pos_; i > 0; --i) {
      const char p = text_[i - 1];
      if (p == '\n') return true;
      if (p != ' ' && p != '\t') return false;
    }
    return true;
  }
  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
        const bool own_line = at_line_start();
        const std::size_t start = pos_ + 2;
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        if (own_line) {
          std::string body = text_.substr(start, pos_ - start);
          if (!body.empty() && body.front() == ' ') body.erase(0, 1);
          while (!body.empty() && (body.back() == ' ' || body.back() == '\r')) body.pop_back();
          comments_[line_] = body;
        }
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        const int start = line_;
        pos_ += 2;
        while (pos_ + 1 < text_.size() && !(text_[pos_] == '*' && text_[pos_ + 1] == '/')) {
          if (text_[pos_] == '\n') ++line_;
          ++pos_;
        }
        if (pos_ + 1 >= text_.size()) fail(start, "unterminated comment");
        pos_ += 2;
      } else {
        return;
      }
    }
  }

  const std::string& path_;
  const std::string& text_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::map<int, std::string> comments_;
};

// A member type as written, before declarators add array dimensions.
struct TypeSpec {
  ElementType element;
  Collection collection = Collection::kSingle;
  std::uint32_t length = 0;
};

struct Symbols {
  std::map<std::string, std::unique_ptr<StructType>> structs;  // by IDL scoped name
  std::map<std::string, TypeSpec> typedefs;                    // by IDL scoped name
};

std::string join_scope(const std::vector<std::string>& scope, const std::string& name) {
  std::string out;
  for (const auto& s : scope) out += s + "::";
  return out + name;
}

class Parser {
 public:
  Parser(const IdlSource& file, Symbols& symbols, std::function<void(const std::string&, int)> include)
      : file_(file), symbols_(symbols), include_(std::move(include)) {
    Lexer lexer(file.path, file.text);
    tokens_ = lexer.run();
    comments_ = lexer.comments();
  }

  void run() {
    while (!at_end()) definition();
    if (!scope_.empty()) fail("missing '}' closing module " + scope_.back());
  }

 private:
  [[noreturn]] void fail(const std::string& what, int line = -1) const {
    throw InvalidInput(file_.path + ":" + std::to_string(line < 0 ? peek().line : line) + ": " + what);
  }
  const Token& peek(std::size_t ahead = 0) const { return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)]; }
  bool at_end() const { return peek().kind == Token::Kind::kEnd; }
  const Token& next() {
    const Token& t = peek();
    if (pos_ < tokens_.size() - 1) ++pos_;
    return t;
  }
  bool accept(std::string_view punct_or_word) {
    if ((peek().kind == Token::Kind::kPunct || peek().kind == Token::Kind::kIdent) && peek().text == punct_or_word) {
      next();
      return true;
    }
    return false;
  }
  void expect(std::string_view what) {
    if (!accept(what)) fail("expected '" + std::string(what) + "' but found " + describe(peek()));
  }
  static std::string describe(const Token& t) {
    if (t.kind == Token::Kind::kEnd) return "the end of the file";
    return "'" + t.text + "'";
  }
  std::string identifier(const char* what) {
    if (peek().kind != Token::Kind::kIdent) fail(std::string("expected ") + what + " but found " + describe(peek()));
    return next().text;
  }
  std::uint32_t positive_integer(const char* what) {
    const Token& t = peek();
    if (t.kind != Token::Kind::kNumber)
      fail(std::string("expected ") + what + " (a positive integer literal) but found " + describe(t) +
           " (constant expressions are not supported)");
    next();
    std::uint64_t v = 0;
    for (char c : t.text) {
      if (!std::isdigit(static_cast<unsigned char>(c))) fail(std::string("bad ") + what + " '" + t.text + "'", t.line);
      v = v * 10 + static_cast<std::uint64_t>(c - '0');
      if (v > 0xffffffffu) fail(std::string(what) + " '" + t.text + "' is too large", t.line);
    }
    if (v == 0) fail(std::string(what) + " must be positive, not 0", t.line);
    return static_cast<std::uint32_t>(v);
  }

  void directive(const Token& t) {
    std::string_view d = t.text;
    d.remove_prefix(1);
    while (!d.empty() && (d.front() == ' ' || d.front() == '\t')) d.remove_prefix(1);
    auto word_end = d.find_first_of(" \t");
    const std::string word(d.substr(0, word_end));
    if (word == "include") {
      std::string_view rest = word_end == std::string_view::npos ? std::string_view() : d.substr(word_end);
      const auto open = rest.find_first_of("\"<");
      const auto close = open == std::string_view::npos ? open : rest.find_first_of("\">", open + 1);
      if (open == std::string_view::npos || close == std::string_view::npos)
        fail("malformed #include: " + t.text, t.line);
      include_(std::string(rest.substr(open + 1, close - open - 1)), t.line);
    } else if (word == "ifndef" || word == "define" || word == "endif" || word == "pragma") {
      // Include guards: every file is parsed once anyway.
    } else {
      fail("unsupported preprocessor directive: " + t.text, t.line);
    }
  }

  // Annotations before a definition or member. Returns nothing; rejects the ones that change the wire.
  void annotations() {
    while (peek().kind == Token::Kind::kPunct && peek().text == "@") {
      const int line = peek().line;
      next();
      std::string name = identifier("an annotation name");
      while (accept("::")) name = identifier("an annotation name");
      std::string args;
      if (accept("(")) {
        int depth = 1;
        while (depth > 0) {
          if (at_end()) fail("unterminated annotation @" + name, line);
          const Token& t = next();
          if (t.kind == Token::Kind::kPunct && t.text == "(") ++depth;
          if (t.kind == Token::Kind::kPunct && t.text == ")") --depth;
          if (depth > 0) args += t.text;
        }
      }
      static const std::set<std::string> ignored = {"verbatim", "default", "unit",   "range", "min",
                                                    "max",      "final",   "nested", "topic", "transfer_mode"};
      if (name == "extensibility") {
        std::string a = args;
        std::transform(a.begin(), a.end(), a.begin(), [](unsigned char c) { return std::toupper(c); });
        if (a != "FINAL") fail("@extensibility(" + args + ") is not supported: only final types", line);
      } else if (!ignored.count(name)) {
        fail("annotation @" + name + " is not supported (plain final keyless types only)", line);
      }
    }
  }

  void definition() {
    while (peek().kind == Token::Kind::kDirective) {
      directive(next());
      if (at_end()) return;
    }
    decl_start_line_ = peek().line;
    annotations();
    const Token& t = peek();
    if (t.kind == Token::Kind::kPunct && t.text == ";") {
      next();
      return;
    }
    if (t.kind == Token::Kind::kPunct && t.text == "}") {
      if (scope_.empty()) fail("unbalanced '}'");
      next();
      expect(";");
      scope_.pop_back();
      return;
    }
    if (t.kind != Token::Kind::kIdent) fail("expected a definition but found " + describe(t));
    if (t.text == "module") {
      next();
      scope_.push_back(identifier("a module name"));
      expect("{");
      return;  // its definitions follow at this level; '}' pops the scope
    }
    if (t.text == "struct") return struct_def();
    if (t.text == "typedef") return typedef_def();
    fail("'" + t.text + "' definitions are not supported (only module, struct and typedef)");
  }

  void struct_def() {
    const int line = next().line;
    // Documentation: the comment block at the top of the file, then the one directly above the struct.
    std::vector<std::string> doc;
    for (int l = 1; comments_.count(l); ++l) doc.push_back(comments_.at(l));
    const std::vector<std::string> above = comment_above(decl_start_line_);
    if (!above.empty() && decl_start_line_ - static_cast<int>(above.size()) > 1) {
      if (!doc.empty()) doc.push_back("");
      doc.insert(doc.end(), above.begin(), above.end());
    }
    const std::string name = identifier("a struct name");
    if (accept(";")) fail("forward declaration of struct " + name + " is not supported", line);
    if (accept(":")) fail("struct inheritance (" + name + " : ...) is not supported", line);
    const std::string scoped = join_scope(scope_, name);
    if (symbols_.structs.count(scoped)) {
      fail("struct " + scoped + " is defined twice (first at " + symbols_.structs.at(scoped)->origin() + ")", line);
    }
    auto type = std::make_unique<StructType>(scope_, name, file_.path + ":" + std::to_string(line));
    type->set_comment(std::move(doc));
    expect("{");
    while (!accept("}")) {
      if (at_end()) fail("missing '}' closing struct " + name);
      if (peek().kind == Token::Kind::kDirective) fail("preprocessor directive inside struct " + name);
      member(*type);
    }
    expect(";");
    if (type->members().empty()) fail("struct " + scoped + " has no members", line);
    symbols_.structs.emplace(scoped, std::move(type));
  }

  void member(StructType& type) {
    const std::vector<std::string> doc = comment_above(peek().line);
    annotations();
    const int line = peek().line;
    const TypeSpec spec = type_spec();
    do {
      const int decl_line = peek().line;
      Member m;
      m.name = identifier("a member name");
      m.origin = file_.path + ":" + std::to_string(decl_line);
      m.comment = doc;
      apply_declarator(spec, m, decl_line);
      if (type.find(m.name)) fail("member '" + m.name + "' declared twice in " + type.name(), decl_line);
      type.add_member(std::move(m));
    } while (accept(","));
    (void)line;
    expect(";");
  }

  void apply_declarator(const TypeSpec& spec, Member& m, int line) {
    m.element = spec.element;
    m.collection = spec.collection;
    m.length = spec.length;
    if (accept("[")) {
      const std::uint32_t n = positive_integer("an array length");
      expect("]");
      if (peek().kind == Token::Kind::kPunct && peek().text == "[")
        fail("multi-dimensional array '" + m.name + "' is not supported", line);
      if (spec.collection != Collection::kSingle)
        fail("array of " + std::string(spec.collection == Collection::kArray ? "arrays" : "sequences") + " ('" +
                 m.name + "') is not supported (no .msg equivalent)",
             line);
      m.collection = Collection::kArray;
      m.length = n;
    }
  }

  void typedef_def() {
    const int line = next().line;
    const TypeSpec spec = type_spec();
    Member m;
    m.name = identifier("a typedef name");
    apply_declarator(spec, m, line);
    expect(";");
    const std::string scoped = join_scope(scope_, m.name);
    if (symbols_.typedefs.count(scoped) || symbols_.structs.count(scoped))
      fail("'" + scoped + "' is defined twice", line);
    symbols_.typedefs[scoped] = TypeSpec{m.element, m.collection, m.length};
  }

  std::optional<Primitive> primitive_keyword() {
    static const std::map<std::string, Primitive> simple = {
        {"boolean", Primitive::kBool},   {"octet", Primitive::kOctet},   {"char", Primitive::kChar},
        {"int8", Primitive::kInt8},      {"uint8", Primitive::kUInt8},   {"int16", Primitive::kInt16},
        {"uint16", Primitive::kUInt16},  {"int32", Primitive::kInt32},   {"uint32", Primitive::kUInt32},
        {"int64", Primitive::kInt64},    {"uint64", Primitive::kUInt64}, {"float", Primitive::kFloat32},
        {"double", Primitive::kFloat64}, {"short", Primitive::kInt16},
    };
    const Token& t = peek();
    if (t.kind != Token::Kind::kIdent) return std::nullopt;
    if (auto it = simple.find(t.text); it != simple.end()) {
      next();
      return it->second;
    }
    if (t.text == "long") {
      next();
      if (accept("long")) return Primitive::kInt64;
      if (peek().kind == Token::Kind::kIdent && peek().text == "double") fail("long double is not supported");
      return Primitive::kInt32;
    }
    if (t.text == "unsigned") {
      next();
      if (accept("short")) return Primitive::kUInt16;
      if (accept("long")) return accept("long") ? Primitive::kUInt64 : Primitive::kUInt32;
      fail("expected short or long after unsigned");
    }
    return std::nullopt;
  }

  TypeSpec type_spec() {
    TypeSpec spec;
    const Token& t = peek();
    if (t.kind != Token::Kind::kIdent && !(t.kind == Token::Kind::kPunct && t.text == "::"))
      fail("expected a member type but found " + describe(t));
    if (auto p = primitive_keyword()) {
      spec.element.kind = ElementType::Kind::kPrimitive;
      spec.element.primitive = *p;
      return spec;
    }
    static const std::set<std::string> unsupported = {"wchar",   "wstring",   "map",   "fixed", "any",
                                                      "Object",  "ValueBase", "union", "enum",  "bitset",
                                                      "bitmask", "int",       "uint"};
    if (t.kind == Token::Kind::kIdent && unsupported.count(t.text))
      fail("type '" + t.text + "' is not supported (plain members only)");
    if (accept("string")) {
      spec.element.kind = ElementType::Kind::kString;
      if (accept("<")) {
        spec.element.string_bound = positive_integer("a string bound");
        expect(">");
      }
      return spec;
    }
    if (accept("sequence")) {
      const int line = t.line;
      expect("<");
      const TypeSpec inner = type_spec();
      if (inner.collection != Collection::kSingle)
        fail("sequence of " + std::string(inner.collection == Collection::kArray ? "arrays" : "sequences") +
                 " is not supported (no .msg equivalent)",
             line);
      spec.element = inner.element;
      spec.collection = Collection::kSequence;
      if (accept(",")) spec.length = positive_integer("a sequence bound");
      expect(">");
      return spec;
    }
    // A scoped name: a typedef or a struct declared before this point.
    const int line = t.line;
    bool absolute = accept("::");
    std::string name = identifier("a type name");
    while (accept("::")) name += "::" + identifier("a type name");
    if (auto r = resolve(name, absolute)) return *r;
    fail("unknown type '" + name + "' (not a primitive and not declared before this point; missing #include?)", line);
  }

  std::optional<TypeSpec> resolve(const std::string& name, bool absolute) const {
    // IDL name lookup: innermost enclosing scope first, then outwards.
    std::vector<std::string> scope = absolute ? std::vector<std::string>{} : scope_;
    while (true) {
      const std::string scoped = join_scope(scope, name);
      if (auto it = symbols_.structs.find(scoped); it != symbols_.structs.end()) {
        TypeSpec spec;
        spec.element.kind = ElementType::Kind::kStruct;
        spec.element.struct_type = it->second.get();
        return spec;
      }
      if (auto it = symbols_.typedefs.find(scoped); it != symbols_.typedefs.end()) return it->second;
      if (scope.empty()) return std::nullopt;
      scope.pop_back();
    }
  }

  const IdlSource& file_;
  Symbols& symbols_;
  std::function<void(const std::string&, int)> include_;
  // The block of comment lines directly above a line.
  std::vector<std::string> comment_above(int line) const {
    std::vector<std::string> out;
    for (int l = line - 1; comments_.count(l); --l) out.insert(out.begin(), comments_.at(l));
    return out;
  }

  std::vector<Token> tokens_;
  std::map<int, std::string> comments_;
  std::size_t pos_ = 0;
  int decl_start_line_ = 0;
  std::vector<std::string> scope_;
};

}  // namespace

struct TypeRegistry::Impl {
  std::vector<IdlSource> sources;
  std::map<std::string, std::unique_ptr<StructType>> structs;  // by IDL scoped name
};

TypeRegistry::TypeRegistry() : impl_(std::make_unique<Impl>()) {}
TypeRegistry::~TypeRegistry() = default;
TypeRegistry::TypeRegistry(TypeRegistry&&) noexcept = default;
TypeRegistry& TypeRegistry::operator=(TypeRegistry&&) noexcept = default;

TypeRegistry TypeRegistry::from_idl(const std::vector<IdlSource>& files) {
  TypeRegistry reg;
  reg.impl_->sources = files;
  Symbols symbols;
  std::map<std::string, int> state;  // 1 parsing, 2 done
  std::function<void(const IdlSource&)> parse_file;
  auto find_file = [&](const std::string& path) -> const IdlSource* {
    for (const auto& f : reg.impl_->sources)
      if (f.path == path) return &f;
    return nullptr;
  };
  parse_file = [&](const IdlSource& file) {
    if (state[file.path]) return;  // done, or an include cycle: each file is read once
    state[file.path] = 1;
    auto include = [&](const std::string& target, int line) {
      const IdlSource* inc = find_file(target);
      if (!inc) {
        const auto slash = file.path.rfind('/');
        if (slash != std::string::npos) inc = find_file(file.path.substr(0, slash + 1) + target);
      }
      if (!inc)
        throw InvalidInput(file.path + ":" + std::to_string(line) + ": included file '" + target +
                           "' is not among the IDL files");
      parse_file(*inc);
    };
    Parser(file, symbols, include).run();
    state[file.path] = 2;
  };
  for (const auto& f : reg.impl_->sources) parse_file(f);
  reg.impl_->structs = std::move(symbols.structs);
  return reg;
}

const TypeRegistry& TypeRegistry::builtin() {
  static const TypeRegistry reg = [] {
    std::vector<IdlSource> files;
    for (const auto& f : tactile::idl::embedded_files()) files.push_back({std::string(f.path), std::string(f.text)});
    return from_idl(files);
  }();
  return reg;
}

const StructType* TypeRegistry::find(std::string_view name) const noexcept {
  if (!name_form(name)) {
    return nullptr;
  }
  try {
    const auto it = impl_->structs.find(to_idl_name(name));
    return it == impl_->structs.end() ? nullptr : it->second.get();
  } catch (...) {
    return nullptr;
  }
}

const StructType& TypeRegistry::at(std::string_view name) const {
  if (const StructType* t = find(name)) return *t;
  std::string known;
  for (const auto& [n, t] : impl_->structs) known += (known.empty() ? "" : ", ") + t->ros_name();
  throw InvalidInput("unknown message type '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<const StructType*> TypeRegistry::types() const {
  std::vector<const StructType*> out;
  for (const auto& [n, t] : impl_->structs) out.push_back(t.get());
  return out;
}

const std::vector<IdlSource>& TypeRegistry::sources() const { return impl_->sources; }

}  // namespace tactile::typesys
