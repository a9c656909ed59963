#include "idl_to_msg.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rotorguard::ros2_msgs {
namespace fs = std::filesystem;

bool is_valid_field_name(const std::string& name) {
  // rosidl_adapter.parser.VALID_FIELD_NAME_PATTERN, and no word that breaks
  // the C++ or Python code rosidl generates from it.
  static const std::regex pattern("^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$");
  static const std::set<std::string> reserved = {
      "and", "as", "assert", "async", "await", "auto", "bool", "break", "case", "catch", "char", "class", "const",
      "continue", "def", "default", "del", "delete", "do", "double", "elif", "else", "enum", "except", "explicit",
      "extern", "false", "finally", "float", "for", "friend", "from", "global", "goto", "if", "import", "in", "inline",
      "int", "is", "lambda", "long", "namespace", "new", "none", "nonlocal", "not", "operator", "or", "pass",
      "private", "protected", "public", "raise", "register", "return", "short", "signed", "sizeof", "static",
      "struct", "switch", "template", "this", "throw", "true", "try", "typedef", "typename", "union", "unsigned",
      "using", "virtual", "void", "volatile", "while", "with", "yield"};
  return std::regex_match(name, pattern) && !reserved.count(name);
}

bool is_valid_message_name(const std::string& name) {
  static const std::regex pattern("^[A-Z][A-Za-z0-9]*$");
  return std::regex_match(name, pattern);
}

bool is_valid_constant_name(const std::string& name) {
  static const std::regex pattern("^[A-Z]([A-Z0-9_]?[A-Z0-9]+)*$");
  return std::regex_match(name, pattern);
}

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// ---------------------------------------------------------------- lexer

struct Token {
  enum Kind { kIdent, kNumber, kPunct, kString, kComment, kDirective, kEnd } kind = kEnd;
  std::string text;
  int line = 0;
  int column = 0;       // of a comment's text
  bool own_line = false;  // a comment with nothing before it on its line
};

std::vector<Token> lex(const std::string& src, const std::string& file) {
  std::vector<Token> out;
  int line = 1;
  std::size_t line_start = 0;
  bool line_has_token = false;
  const auto push = [&](Token::Kind k, std::string text, std::size_t at) {
    Token t;
    t.kind = k, t.text = std::move(text), t.line = line, t.column = int(at - line_start);
    t.own_line = !line_has_token;
    if (k != Token::kComment) line_has_token = true;
    out.push_back(std::move(t));
  };
  std::size_t i = 0;
  while (i < src.size()) {
    const char c = src[i];
    if (c == '\n') {
      ++line, ++i, line_start = i, line_has_token = false;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (src.compare(i, 2, "//") == 0) {
      const std::size_t end = std::min(src.find('\n', i), src.size());
      std::size_t text_at = i + 2;
      if (text_at < end && src[text_at] == ' ') ++text_at;
      std::string text = src.substr(text_at, end - text_at);  // its indentation kept
      while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
      push(Token::kComment, text, text_at);
      i = end;
    } else if (src.compare(i, 2, "/*") == 0) {
      const std::size_t end = src.find("*/", i + 2);
      if (end == std::string::npos) fail(file + ":" + std::to_string(line), "unterminated /* comment");
      for (std::size_t k = i; k < end; ++k) {
        if (src[k] == '\n') ++line, line_start = k + 1;
      }
      i = end + 2;
    } else if (c == '#' && !line_has_token) {
      const std::size_t end = std::min(src.find('\n', i), src.size());
      push(Token::kDirective, trim(src.substr(i + 1, end - i - 1)), i);
      i = end;
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < src.size() && (std::isalnum(static_cast<unsigned char>(src[j])) || src[j] == '_')) ++j;
      push(Token::kIdent, src.substr(i, j - i), i);
      i = j;
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '-' && i + 1 < src.size() && std::isdigit(static_cast<unsigned char>(src[i + 1])))) {
      std::size_t j = i + 1;
      while (j < src.size() && (std::isalnum(static_cast<unsigned char>(src[j])) || src[j] == '.')) ++j;
      push(Token::kNumber, src.substr(i, j - i), i);
      i = j;
    } else if (c == '"') {
      std::size_t j = i + 1;
      while (j < src.size() && src[j] != '"') j += src[j] == '\\' ? 2 : 1;
      push(Token::kString, src.substr(i + 1, j - i - 1), i);
      i = j + 1;
    } else if (src.compare(i, 2, "::") == 0) {
      push(Token::kPunct, "::", i);
      i += 2;
    } else {
      push(Token::kPunct, std::string(1, c), i);
      ++i;
    }
  }
  Token end;
  end.line = line;
  out.push_back(end);
  return out;
}

// ---------------------------------------------------------------- model

struct TypeRef {
  enum Kind { kPrimitive, kString, kWString, kSequence, kNamed } kind = kPrimitive;
  std::string name;                // ROS primitive (float64, ...) or the scoped name as written
  std::uint64_t bound = 0;         // string<N>, sequence<T, N>
  std::shared_ptr<TypeRef> element;  // sequence
  std::vector<std::string> scope;  // where a named type was written (for lookup)
  std::vector<std::uint64_t> dims;  // through a typedef of an array
};

struct Member {
  std::string name;
  TypeRef type;
  std::vector<std::uint64_t> dims;
  bool key = false;
  std::vector<std::string> before;   // own-line comments just before it
  std::vector<std::string> comment;  // trailing, continued on aligned lines
  int comment_column = -1;
  std::string where;
};

struct Enumerator {
  std::string name;
  std::uint64_t value = 0;
  std::string comment;
};

struct Decl {
  enum Kind { kStruct, kEnum, kTypedef, kUnsupported } kind = kStruct;
  std::vector<std::string> scope;  // enclosing modules
  std::string name;
  std::string file;                // relative label, e.g. idl/Detection.idl
  std::string where;
  bool top = false;                // from a top-level .idl file
  std::vector<std::string> doc;
  std::vector<Member> members;           // struct
  std::vector<std::string> trailing;     // comment lines before '}'
  std::vector<Enumerator> enumerators;   // enum
  TypeRef alias;                          // typedef
  std::vector<std::uint64_t> alias_dims;
  std::string why_unsupported;
  std::string qualified() const {
    std::string q;
    for (const auto& s : scope) q += s + "::";
    return q + name;
  }
};

class IdlSet {
 public:
  IdlSet(fs::path root, std::string label) : root_(std::move(root)), label_(std::move(label)) {}

  void parse_file(const fs::path& path, bool top);
  const std::vector<std::unique_ptr<Decl>>& decls() const { return decls_; }
  const Decl* find(const std::vector<std::string>& scope, const std::string& written) const;

 private:
  friend class Parser;
  fs::path root_;
  std::string label_;
  std::set<std::string> parsed_;
  std::vector<std::unique_ptr<Decl>> decls_;
  std::map<std::string, Decl*> by_name_;
};

class Parser {
 public:
  Parser(IdlSet& set, std::vector<Token> tokens, std::string file, fs::path path, bool top)
      : set_(set), t_(std::move(tokens)), file_(std::move(file)), path_(std::move(path)), top_(top) {}

  void run() {
    header_ = leading_comments();
    std::vector<std::string> scope;
    while (peek().kind != Token::kEnd) definition(scope);
  }

 private:
  // The comment lines at the top of the file.
  std::vector<std::string> leading_comments() {
    std::vector<std::string> lines;
    while (t_[i_].kind == Token::kComment) lines.push_back(t_[i_++].text);
    return lines;
  }

  // Skips comments, remembering them: own-line ones become `pending_`
  // (or continue the last trailing comment when aligned with it), trailing
  // ones go to the member or enumerator that owns the line.
  void absorb_comments() {
    while (t_[i_].kind == Token::kComment || t_[i_].kind == Token::kDirective) {
      const Token& c = t_[i_++];
      if (c.kind == Token::kDirective) {
        directive(c);
        continue;
      }
      if (!c.own_line && trailing_ != nullptr) {
        trailing_->push_back(c.text);
        if (trailing_column_ != nullptr) *trailing_column_ = c.column;
      } else if (c.own_line && trailing_ != nullptr && trailing_column_ != nullptr && *trailing_column_ == c.column &&
                 !trailing_->empty()) {
        trailing_->push_back(c.text);
      } else {
        pending_.push_back(c.text);
        trailing_ = nullptr, trailing_column_ = nullptr;
      }
    }
  }
  const Token& peek() {
    absorb_comments();
    return t_[i_];
  }
  Token next() {
    absorb_comments();
    const Token t = t_[i_];
    if (t.kind != Token::kEnd) ++i_;
    if (t.line != trailing_line_) trailing_ = nullptr, trailing_column_ = nullptr;
    return t;
  }
  std::string where(const Token& t) const { return file_ + ":" + std::to_string(t.line); }
  [[noreturn]] void error(const Token& t, const std::string& what) const { fail(where(t), what); }
  Token expect(const std::string& punct_or_word) {
    const Token t = next();
    if (t.text != punct_or_word || t.kind == Token::kString || t.kind == Token::kComment) {
      error(t, "expected '" + punct_or_word + "', found '" + t.text + "'");
    }
    return t;
  }
  std::string ident() {
    const Token t = next();
    if (t.kind != Token::kIdent) error(t, "expected a name, found '" + t.text + "'");
    return t.text;
  }
  std::uint64_t number() {
    const Token t = next();
    if (t.kind != Token::kNumber) error(t, "expected a number, found '" + t.text + "'");
    try {
      std::size_t used = 0;
      const unsigned long long v = std::stoull(t.text, &used, 0);
      if (used != t.text.size()) throw std::invalid_argument("");
      return v;
    } catch (const std::exception&) {
      error(t, "'" + t.text + "' is not a non-negative integer");
    }
  }
  // Attaches the comments that follow on the same line as `line` to `target`.
  void own_trailing(std::vector<std::string>* target, int* column, int line) {
    trailing_ = target, trailing_column_ = column, trailing_line_ = line;
  }
  std::vector<std::string> take_pending() {
    std::vector<std::string> p;
    p.swap(pending_);
    return p;
  }

  void directive(const Token& d) {
    static const std::regex include(R"(include\s*[<"]([^>"]+)[>"])");
    std::smatch m;
    if (!std::regex_match(d.text, m, include)) return;  // #pragma, guards: nothing for the messages
    const fs::path rel = m[1].str();
    fs::path found;
    for (const fs::path& dir : {path_.parent_path(), set_.root_}) {
      if (fs::exists(dir / rel)) {
        found = dir / rel;
        break;
      }
    }
    if (found.empty()) error(d, "#include \"" + rel.string() + "\": no such file beside it or in " + set_.label_);
    set_.parse_file(found, fs::equivalent(found.parent_path(), set_.root_));
  }

  struct Annotations {
    bool key = false;
    bool has_value = false;
    std::uint64_t value = 0;
  };
  Annotations annotations() {
    Annotations a;
    while (peek().text == "@" && peek().kind == Token::kPunct) {
      next();
      const Token name = next();
      std::string args;
      if (peek().text == "(") {
        next();
        for (int depth = 1; depth > 0;) {
          const Token t = next();
          if (t.kind == Token::kEnd) error(name, "unterminated annotation");
          if (t.text == "(") ++depth;
          if (t.text == ")" && --depth == 0) break;
          args += t.text;
        }
      }
      const std::string n = name.text;
      if (n == "key" || n == "Key") {
        a.key = args.empty() || args == "TRUE" || args == "true";
      } else if (n == "value") {
        a.has_value = true;
        try {
          a.value = std::stoull(args, nullptr, 0);
        } catch (const std::exception&) {
          error(name, "@value(" + args + "): not a non-negative integer");
        }
      } else if (n == "final" || n == "nested" || n == "topic" || n == "verbatim" || n == "default" ||
                 n == "unit" || n == "range" || n == "min" || n == "max" || n == "extensibility") {
        if (n == "extensibility" && args != "FINAL") {
          error(name, "@extensibility(" + args + "): a ROS 2 message is FINAL (plain CDR)");
        }
      } else {
        error(name, "@" + n + ": changes what goes on the wire or has no ROS 2 equivalent");
      }
    }
    return a;
  }

  TypeRef type_spec(const std::vector<std::string>& scope) {
    const Token t = next();
    TypeRef r;
    const auto prim = [&](const char* ros) {
      r.kind = TypeRef::kPrimitive, r.name = ros;
      return r;
    };
    const std::string& w = t.text;
    if (w == "sequence") {
      expect("<");
      r.kind = TypeRef::kSequence;
      r.element = std::make_shared<TypeRef>(type_spec(scope));
      if (peek().text == ",") next(), r.bound = number();
      expect(">");
      if (r.element->kind == TypeRef::kSequence) error(t, "a sequence of sequences has no ROS 2 equivalent");
      return r;
    }
    if (w == "string" || w == "wstring") {
      r.kind = w == "string" ? TypeRef::kString : TypeRef::kWString;
      if (peek().text == "<") next(), r.bound = number(), expect(">");
      return r;
    }
    if (w == "unsigned") {
      const std::string a = ident();
      if (a == "short") return prim("uint16");
      if (a == "long") {
        if (peek().text == "long") return next(), prim("uint64");
        return prim("uint32");
      }
      error(t, "unsigned " + a + ": not an IDL integer type");
    }
    if (w == "long") {
      if (peek().text == "long") return next(), prim("int64");
      if (peek().text == "double") error(t, "long double has no ROS 2 equivalent");
      return prim("int32");
    }
    static const std::map<std::string, std::string> single = {
        {"boolean", "bool"},   {"octet", "uint8"},    {"char", "char"},      {"short", "int16"},
        {"float", "float32"},  {"double", "float64"}, {"int8", "int8"},      {"uint8", "uint8"},
        {"int16", "int16"},    {"uint16", "uint16"},  {"int32", "int32"},    {"uint32", "uint32"},
        {"int64", "int64"},    {"uint64", "uint64"}};
    if (const auto it = single.find(w); it != single.end()) return prim(it->second.c_str());
    if (w == "wchar" || w == "any" || w == "fixed" || w == "Object") error(t, w + " has no ROS 2 equivalent");
    // A scoped name.
    std::string name;
    Token at = t;
    if (w == "::") {
      name = "::", at = next();
    }
    if (at.kind != Token::kIdent) error(at, "expected a type, found '" + at.text + "'");
    name += at.text;
    while (peek().text == "::") next(), name += "::" + ident();
    r.kind = TypeRef::kNamed, r.name = name, r.scope = scope;
    return r;
  }

  std::vector<std::uint64_t> dims() {
    std::vector<std::uint64_t> d;
    while (peek().text == "[") {
      next();
      d.push_back(number());
      expect("]");
    }
    return d;
  }

  Decl* add(Decl::Kind kind, const std::vector<std::string>& scope, const std::string& name, const Token& at) {
    auto d = std::make_unique<Decl>();
    d->kind = kind, d->scope = scope, d->name = name, d->file = file_, d->where = where(at), d->top = top_;
    Decl* raw = d.get();
    const std::string q = d->qualified();
    if (const auto it = set_.by_name_.find(q); it != set_.by_name_.end()) {
      error(at, q + " is defined twice (first at " + it->second->where + ")");
    }
    set_.by_name_[q] = raw;
    set_.decls_.push_back(std::move(d));
    return raw;
  }

  void definition(std::vector<std::string>& scope) {
    const Annotations ann = annotations();
    (void)ann;
    const Token kw = next();
    if (kw.kind == Token::kEnd) return;
    if (kw.text == "module") {
      scope.push_back(ident());
      expect("{");
      take_pending();
      while (peek().text != "}") {
        if (peek().kind == Token::kEnd) error(kw, "module " + scope.back() + " is not closed");
        definition(scope);
      }
      next();
      if (peek().text == ";") next();
      take_pending();
      scope.pop_back();
    } else if (kw.text == "struct") {
      struct_def(scope, kw);
    } else if (kw.text == "enum") {
      enum_def(scope, kw);
    } else if (kw.text == "typedef") {
      TypeRef alias = type_spec(scope);
      do {
        const Token name_at = peek();
        Decl* d = add(Decl::kTypedef, scope, ident(), name_at);
        d->alias = alias, d->alias_dims = dims();
      } while (peek().text == "," && (next(), true));
      expect(";");
      take_pending();
    } else if (kw.text == "const") {
      skip_to(";");
      take_pending();
    } else if (kw.text == "union" || kw.text == "bitset" || kw.text == "bitmask" || kw.text == "interface" ||
               kw.text == "exception" || kw.text == "valuetype") {
      const Token name_at = peek();
      Decl* d = add(Decl::kUnsupported, scope, ident(), name_at);
      d->why_unsupported = kw.text + " " + d->name + " (" + d->where + ") has no ROS 2 message equivalent";
      skip_to(";");
      take_pending();
    } else if (kw.text == ";") {
      // an empty declaration
    } else {
      error(kw, "unexpected '" + kw.text + "'");
    }
  }

  void skip_to(const std::string& end) {
    for (int depth = 0;;) {
      const Token t = next();
      if (t.kind == Token::kEnd) error(t, "missing '" + end + "'");
      if (t.text == "{") ++depth;
      if (t.text == "}") --depth;
      if (depth == 0 && t.text == end) return;
    }
  }

  void struct_def(const std::vector<std::string>& scope, const Token& kw) {
    std::vector<std::string> doc = take_pending();
    const Token name_at = peek();
    const std::string name = ident();
    if (peek().text == ";") {  // forward declaration
      next();
      return;
    }
    if (peek().text == ":") error(name_at, "struct " + name + ": inheritance has no ROS 2 equivalent");
    Decl* d = add(Decl::kStruct, scope, name, name_at);
    const Token open = expect("{");
    std::vector<std::string> on_open;
    int on_open_column = -1;
    own_trailing(&on_open, &on_open_column, open.line);
    while (peek().text != "}") {
      if (peek().kind == Token::kEnd) error(kw, "struct " + name + " is not closed");
      member(*d, scope);
    }
    trailing_ = nullptr, trailing_column_ = nullptr;
    d->trailing = take_pending();
    next();
    expect(";");
    doc.insert(doc.end(), on_open.begin(), on_open.end());
    d->doc = doc.empty() ? header_ : doc;
  }

  void member(Decl& d, const std::vector<std::string>& scope) {
    const Annotations ann = annotations();
    std::vector<std::string> before = take_pending();
    const Token first = peek();
    const TypeRef type = type_spec(scope);
    do {
      Member m;
      m.where = where(peek());
      m.name = ident();
      m.type = type;
      m.dims = dims();
      m.key = ann.key;
      m.before = before;
      before.clear();
      d.members.push_back(std::move(m));
    } while (peek().text == "," && (next(), true));
    const Token semi = expect(";");
    own_trailing(&d.members.back().comment, &d.members.back().comment_column, semi.line);
    (void)first;
  }

  void enum_def(const std::vector<std::string>& scope, const Token& kw) {
    std::vector<std::string> doc = take_pending();
    const Token name_at = peek();
    Decl* d = add(Decl::kEnum, scope, ident(), name_at);
    d->doc = doc;
    expect("{");
    std::uint64_t value = 0;
    while (peek().text != "}") {
      if (peek().kind == Token::kEnd) error(kw, "enum " + d->name + " is not closed");
      const Annotations ann = annotations();
      take_pending();
      const Token at = peek();
      Enumerator e;
      e.name = ident();
      if (ann.has_value) value = ann.value;
      e.value = value++;
      std::vector<std::string> lines;
      int column = -1;
      own_trailing(&lines, &column, at.line);
      if (peek().text == ",") next();
      peek();  // absorbs the comment after it
      trailing_ = nullptr, trailing_column_ = nullptr;
      for (const auto& l : lines) e.comment += (e.comment.empty() ? "" : " ") + l;
      d->enumerators.push_back(e);
    }
    next();
    expect(";");
    take_pending();
  }

  IdlSet& set_;
  std::vector<Token> t_;
  std::size_t i_ = 0;
  std::string file_;
  fs::path path_;
  bool top_;
  std::vector<std::string> header_;
  std::vector<std::string> pending_;
  std::vector<std::string>* trailing_ = nullptr;
  int* trailing_column_ = nullptr;
  int trailing_line_ = -1;
};

void IdlSet::parse_file(const fs::path& path, bool top) {
  const std::string key = fs::weakly_canonical(path).string();
  if (!parsed_.insert(key).second) return;
  const std::string label = label_ + "/" + fs::relative(fs::weakly_canonical(path), fs::weakly_canonical(root_)).generic_string();
  Parser(*this, lex(read_text(path), label), label, path, top).run();
}

const Decl* IdlSet::find(const std::vector<std::string>& scope, const std::string& written) const {
  if (written.rfind("::", 0) == 0) {
    const auto it = by_name_.find(written.substr(2));
    return it == by_name_.end() ? nullptr : it->second;
  }
  // Innermost scope first, as IDL resolves names.
  for (std::size_t n = scope.size() + 1; n-- > 0;) {
    std::string q;
    for (std::size_t k = 0; k < n; ++k) q += scope[k] + "::";
    if (const auto it = by_name_.find(q + written); it != by_name_.end()) return it->second;
  }
  return nullptr;
}

// ---------------------------------------------------------------- messages

struct MsgField {
  std::string type;  // uint32, float64[3], ImuSample[], px4_msgs/Foo
  const Decl* enumeration = nullptr;
};

class MessageWriter {
 public:
  MessageWriter(const IdlSet& set, const PackageOptions& options) : set_(set), options_(options) {}

  std::string message(const Decl& s) {
    if (!is_valid_message_name(s.name)) {
      fail(s.where, "struct " + s.name + ": not a ROS 2 message name (CamelCase: ^[A-Z][A-Za-z0-9]*$)");
    }
    std::vector<std::pair<const Member*, MsgField>> fields;
    std::vector<const Decl*> enums;
    std::set<std::string> names;
    for (const Member& m : s.members) {
      if (!is_valid_field_name(m.name)) {
        fail(m.where, s.name + "." + m.name +
                          ": not a ROS 2 field name (lower snake case, ^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$, no "
                          "C++ or Python keyword)");
      }
      MsgField f = field(m, s);
      if (f.enumeration && std::find(enums.begin(), enums.end(), f.enumeration) == enums.end()) {
        enums.push_back(f.enumeration);
      }
      fields.emplace_back(&m, f);
    }
    std::ostringstream out;
    out << "# " << s.qualified() << " of " << s.file << " as a ROS 2 message, generated by\n"
        << "# rotorguard-ros2-msgs: edit the IDL, not this file. Same fields, same order,\n"
        << "# same CDR as rotorguard's own type, without its DDS key.\n";
    if (!s.doc.empty()) {
      out << "#\n";
      for (const auto& line : s.doc) out << comment_line(line) << "\n";
    }
    for (const Decl* e : enums) {
      out << "\n# " << e->qualified() << " (an IDL enum: a uint32 on the wire)\n";
      for (const auto& k : e->enumerators) {
        if (!is_valid_constant_name(k.name)) {
          fail(e->where, e->name + "::" + k.name + ": not a ROS 2 constant name (^[A-Z]([A-Z0-9_]?[A-Z0-9]+)*$)");
        }
        if (!names.insert(k.name).second) fail(s.where, s.name + ": constant " + k.name + " twice");
        if (k.value > 0xffffffffull) fail(e->where, e->name + "::" + k.name + " does not fit a uint32");
        std::string line = "uint32 " + k.name + "=" + std::to_string(k.value);
        if (!k.comment.empty()) line += "  # " + k.comment;
        out << line << "\n";
      }
    }
    out << "\n";
    for (const auto& [m, f] : fields) {
      for (const auto& b : m->before) out << comment_line(b) << "\n";
      const std::string decl = f.type + " " + m->name;
      std::vector<std::string> comment = m->comment;
      std::string note;
      if (m->key) note += "DDS key of rotorguard's own topic. ";
      if (f.enumeration) note += f.enumeration->name + ": " + (comment.empty() ? std::string("see its constants") : "");
      if (!note.empty()) {
        if (comment.empty()) comment.push_back("");
        comment.front() = trim(note + comment.front());
      }
      if (comment.empty()) {
        out << decl << "\n";
        continue;
      }
      out << decl << "  " << comment_line(comment.front()) << "\n";
      for (std::size_t k = 1; k < comment.size(); ++k) {
        out << std::string(decl.size() + 2, ' ') << comment_line(comment[k]) << "\n";
      }
    }
    for (const auto& b : s.trailing) out << comment_line(b) << "\n";
    return out.str();
  }

  const std::set<std::string>& depends() const { return depends_; }

 private:
  static std::string comment_line(const std::string& text) { return text.empty() ? "#" : "# " + text; }

  // Follows typedefs; returns the declaration of a named type.
  const Decl* resolve(const TypeRef& t, const std::string& where, TypeRef& out, std::vector<std::uint64_t>& dims) {
    out = t;
    for (int hops = 0; out.kind == TypeRef::kNamed; ++hops) {
      const Decl* d = set_.find(out.scope, out.name);
      if (d == nullptr) fail(where, "unknown type " + out.name);
      if (d->kind == Decl::kUnsupported) fail(where, d->why_unsupported);
      if (d->kind != Decl::kTypedef) return d;
      if (hops > 32) fail(where, "typedef loop at " + d->qualified());
      dims.insert(dims.begin(), d->alias_dims.begin(), d->alias_dims.end());
      out = d->alias;
    }
    return nullptr;
  }

  // The .msg type of one element (no array suffix).
  std::string element(const TypeRef& t, const std::string& where, const Decl*& enumeration,
                      std::vector<std::uint64_t>& dims) {
    TypeRef r;
    const Decl* d = resolve(t, where, r, dims);
    switch (r.kind) {
      case TypeRef::kPrimitive: return r.name;
      case TypeRef::kString: return r.bound ? "string<=" + std::to_string(r.bound) : "string";
      case TypeRef::kWString: return r.bound ? "wstring<=" + std::to_string(r.bound) : "wstring";
      case TypeRef::kSequence: fail(where, "a sequence here (of a sequence or an array) has no ROS 2 equivalent");
      case TypeRef::kNamed: break;
    }
    if (d->kind == Decl::kEnum) {
      enumeration = d;
      return "uint32";
    }
    // A struct: of this package, or of a ROS 2 package (module pkg::msg[::dds_]).
    const bool own = d->scope.size() == 1 && d->scope[0] == "rotorguard";
    if (own) {
      if (!d->top) fail(where, d->qualified() + " is not in a top-level idl file, so not in " + options_.name);
      return d->name;
    }
    const bool ros = (d->scope.size() == 2 && d->scope[1] == "msg") ||
                     (d->scope.size() == 3 && d->scope[1] == "msg" && d->scope[2] == "dds_");
    if (!ros) {
      fail(where, d->qualified() + ": only rotorguard:: and ROS 2 packages' types (pkg::msg::Name) map to messages");
    }
    std::string name = d->name;
    if (d->scope.size() == 3 && !name.empty() && name.back() == '_') name.pop_back();
    depends_.insert(d->scope[0]);
    return d->scope[0] + "/" + name;
  }

  MsgField field(const Member& m, const Decl& s) {
    MsgField f;
    std::vector<std::uint64_t> dims = m.dims;
    if (m.type.kind == TypeRef::kSequence) {
      if (!dims.empty()) fail(m.where, s.name + "." + m.name + ": an array of sequences has no ROS 2 equivalent");
      std::vector<std::uint64_t> inner;
      f.type = element(*m.type.element, m.where, f.enumeration, inner);
      if (!inner.empty()) fail(m.where, s.name + "." + m.name + ": a sequence of arrays has no ROS 2 equivalent");
      f.type += m.type.bound ? "[<=" + std::to_string(m.type.bound) + "]" : "[]";
      return f;
    }
    if (m.type.kind == TypeRef::kNamed) {
      TypeRef r;
      std::vector<std::uint64_t> through;
      resolve(m.type, m.where, r, through);
      if (r.kind == TypeRef::kSequence) {
        if (!dims.empty() || !through.empty()) {
          fail(m.where, s.name + "." + m.name + ": an array of sequences has no ROS 2 equivalent");
        }
        Member copy = m;
        copy.type = r;
        return field(copy, s);
      }
    }
    f.type = element(m.type, m.where, f.enumeration, dims);
    if (dims.size() > 1) fail(m.where, s.name + "." + m.name + ": a multi-dimensional array has no ROS 2 equivalent");
    if (dims.size() == 1) {
      if (dims[0] == 0) fail(m.where, s.name + "." + m.name + ": an array of 0 elements");
      f.type += "[" + std::to_string(dims[0]) + "]";
    }
    return f;
  }

  const IdlSet& set_;
  const PackageOptions& options_;
  std::set<std::string> depends_;
};

std::string package_xml(const PackageOptions& o, const std::set<std::string>& depends) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n"
    << "<?xml-model href=\"http://download.ros.org/schema/package_format3.xsd\" "
       "schematypens=\"http://www.w3.org/2001/XMLSchema\"?>\n"
    << "<!-- Generated by rotorguard-ros2-msgs from rotorguard's " << o.idl_label
    << "/*.idl: edit the IDL, not this file. -->\n"
    << "<package format=\"3\">\n"
    << "  <name>" << o.name << "</name>\n"
    << "  <version>" << o.version << "</version>\n"
    << "  <description>rotorguard's DDS sample types as ROS 2 messages, so that ROS 2 tools read its topics "
       "(rotorguard services started with --ros2-names also or only): /rotorguard/imu, /rotorguard/detection, "
       "...</description>\n"
    << "  <maintainer email=\"rotorguard@localhost\">rotorguard developers</maintainer>\n"
    << "  <license>Proprietary</license>\n\n"
    << "  <buildtool_depend>ament_cmake</buildtool_depend>\n"
    << "  <buildtool_depend>rosidl_default_generators</buildtool_depend>\n";
  for (const auto& d : depends) x << "  <depend>" << d << "</depend>\n";
  x << "  <exec_depend>rosidl_default_runtime</exec_depend>\n"
    << "  <member_of_group>rosidl_interface_packages</member_of_group>\n\n"
    << "  <export>\n    <build_type>ament_cmake</build_type>\n  </export>\n"
    << "</package>\n";
  return x.str();
}

std::string cmake_lists(const PackageOptions& o, const std::vector<std::string>& msgs,
                        const std::set<std::string>& depends) {
  std::ostringstream c;
  c << "# Generated by rotorguard-ros2-msgs from rotorguard's " << o.idl_label
    << "/*.idl: edit the IDL, not this file.\n"
    << "cmake_minimum_required(VERSION 3.8)\n"
    << "project(" << o.name << ")\n\n"
    << "find_package(ament_cmake REQUIRED)\n"
    << "find_package(rosidl_default_generators REQUIRED)\n";
  for (const auto& d : depends) c << "find_package(" << d << " REQUIRED)\n";
  c << "\nrosidl_generate_interfaces(${PROJECT_NAME}\n";
  for (const auto& m : msgs) c << "  \"msg/" << m << ".msg\"\n";
  if (!depends.empty()) {
    c << "  DEPENDENCIES";
    for (const auto& d : depends) c << " " << d;
    c << "\n";
  }
  c << ")\n\n"
    << "ament_export_dependencies(rosidl_default_runtime)\n"
    << "ament_package()\n";
  return c.str();
}

// ---------------------------------------------------------------- .msg -> DDS IDL

struct MsgSpec {
  std::string name;
  struct Field {
    std::string base;     // primitive, Name or pkg/Name
    std::string array;    // "", "[]", "[N]", "[<=N]"
    std::string name;
  };
  std::vector<Field> fields;
  std::string where;
};

MsgSpec parse_msg(const fs::path& file) {
  MsgSpec spec;
  spec.name = file.stem().string();
  std::istringstream in(read_text(file));
  std::string raw;
  for (int line = 1; std::getline(in, raw); ++line) {
    const std::string where = file.filename().string() + ":" + std::to_string(line);
    const std::string text = trim(raw.substr(0, raw.find('#')));
    if (text.empty()) continue;
    std::istringstream words(text);
    std::string type, rest;
    words >> type;
    std::getline(words, rest);
    rest = trim(rest);
    if (rest.empty()) fail(where, "a type without a name");
    static const std::regex constant(R"(^[A-Za-z0-9_]+\s*=.*)");
    if (std::regex_match(rest, constant)) continue;  // a constant: not on the wire
    MsgSpec::Field f;
    f.name = rest.substr(0, rest.find(' '));  // a default value may follow
    const auto bracket = type.find('[');
    f.base = type.substr(0, bracket);
    if (bracket != std::string::npos) f.array = type.substr(bracket);
    spec.fields.push_back(f);
  }
  return spec;
}

std::string idl_type(const std::string& base, const std::string& package, const std::string& where) {
  static const std::map<std::string, std::string> prim = {
      {"bool", "boolean"},  {"byte", "octet"},          {"char", "octet"},           {"int8", "char"},
      {"uint8", "octet"},   {"int16", "short"},         {"uint16", "unsigned short"}, {"int32", "long"},
      {"uint32", "unsigned long"}, {"int64", "long long"}, {"uint64", "unsigned long long"},
      {"float32", "float"}, {"float64", "double"},      {"string", "string"},        {"wstring", "wstring"}};
  if (const auto it = prim.find(base); it != prim.end()) return it->second;
  for (const char* s : {"string<=", "wstring<="}) {
    const std::string p = s;
    if (base.rfind(p, 0) == 0) return p.substr(0, p.size() - 2) + "<" + base.substr(p.size()) + ">";
  }
  const auto slash = base.find('/');
  if (slash == std::string::npos) return base + "_";
  if (base.substr(0, slash) == package) return base.substr(slash + 1) + "_";
  fail(where, base + ": a message of another package (its IDL is not here)");
}

}  // namespace

std::vector<PackageFile> generate_package(const fs::path& idl_dir, const PackageOptions& options) {
  if (!fs::is_directory(idl_dir)) throw std::runtime_error(idl_dir.string() + " is not a directory");
  std::vector<fs::path> top;
  for (const auto& e : fs::directory_iterator(idl_dir)) {
    if (e.is_regular_file() && e.path().extension() == ".idl") top.push_back(e.path());
  }
  std::sort(top.begin(), top.end());
  if (top.empty()) throw std::runtime_error("no .idl file in " + idl_dir.string());
  IdlSet set(idl_dir, options.idl_label);
  for (const auto& p : top) set.parse_file(p, true);

  MessageWriter writer(set, options);
  std::vector<PackageFile> files;
  std::vector<std::string> msgs;
  std::map<std::string, std::string> seen;
  for (const auto& d : set.decls()) {
    if (d->kind != Decl::kStruct || !d->top) continue;
    if (!(d->scope.size() == 1 && d->scope[0] == "rotorguard")) {
      fail(d->where, d->qualified() + ": a top-level idl file's structs are in module rotorguard (foreign types go "
                                      "under " + options.idl_label + "/foreign/)");
    }
    if (const auto it = seen.find(d->name); it != seen.end()) {
      fail(d->where, d->name + " is a message twice (also at " + it->second + ")");
    }
    seen[d->name] = d->where;
    files.push_back({"msg/" + d->name + ".msg", writer.message(*d)});
    msgs.push_back(d->name);
  }
  std::sort(msgs.begin(), msgs.end());
  files.push_back({"package.xml", package_xml(options, writer.depends())});
  files.push_back({"CMakeLists.txt", cmake_lists(options, msgs, writer.depends())});
  std::sort(files.begin(), files.end(), [](const PackageFile& a, const PackageFile& b) { return a.path < b.path; });
  return files;
}

void write_package(const std::vector<PackageFile>& files, const fs::path& dir) {
  fs::create_directories(dir / "msg");
  std::set<std::string> wanted;
  for (const auto& f : files) {
    wanted.insert(f.path);
    const fs::path p = dir / f.path;
    // Unchanged files keep their time stamps (no rebuild downstream).
    if (fs::exists(p) && read_text(p) == f.text) continue;
    std::ofstream out(p, std::ios::binary);
    out << f.text;
    if (!out) throw std::runtime_error("cannot write " + p.string());
  }
  for (const auto& e : fs::directory_iterator(dir / "msg")) {
    if (e.path().extension() == ".msg" && !wanted.count("msg/" + e.path().filename().string())) {
      fs::remove(e.path());
    }
  }
}

std::vector<std::string> compare_package(const std::vector<PackageFile>& files, const fs::path& dir) {
  std::vector<std::string> diffs;
  std::set<std::string> wanted;
  for (const auto& f : files) {
    wanted.insert(f.path);
    const fs::path p = dir / f.path;
    if (!fs::exists(p)) {
      diffs.push_back(f.path + ": missing");
    } else if (read_text(p) != f.text) {
      diffs.push_back(f.path + ": differs from what " + "the IDL gives now");
    }
  }
  if (fs::is_directory(dir / "msg")) {
    for (const auto& e : fs::directory_iterator(dir / "msg")) {
      const std::string rel = "msg/" + e.path().filename().string();
      if (e.path().extension() == ".msg" && !wanted.count(rel)) diffs.push_back(rel + ": no IDL struct makes it");
    }
  }
  std::sort(diffs.begin(), diffs.end());
  return diffs;
}

std::string msg_to_dds_idl(const fs::path& msg_dir, const std::string& package) {
  std::map<std::string, MsgSpec> specs;
  for (const auto& e : fs::directory_iterator(msg_dir)) {
    if (e.path().extension() == ".msg") {
      MsgSpec s = parse_msg(e.path());
      specs[s.name] = s;
    }
  }
  if (specs.empty()) throw std::runtime_error("no .msg file in " + msg_dir.string());
  std::ostringstream out;
  out << "// " << package << " as ROS 2 puts its messages on DDS (rosidl: package::msg::dds_::Name_,\n"
      << "// keyless), written by rotorguard-ros2-msgs --dds-idl from the .msg files.\n"
      << "module " << package << " {\n  module msg {\n    module dds_ {\n";
  std::set<std::string> done, visiting;
  std::function<void(const MsgSpec&)> emit = [&](const MsgSpec& s) {
    if (done.count(s.name)) return;
    if (!visiting.insert(s.name).second) fail(s.name + ".msg", "a message that contains itself");
    std::ostringstream body;
    for (const auto& f : s.fields) {
      const std::string where = s.name + ".msg: " + f.name;
      const std::string own = f.base.rfind(package + "/", 0) == 0 ? f.base.substr(package.size() + 1) : f.base;
      if (specs.count(own)) emit(specs.at(own));
      std::string t = idl_type(f.base, package, where);
      if (f.array.empty()) {
        body << "        " << t << " " << f.name << ";\n";
      } else if (f.array == "[]") {
        body << "        sequence<" << t << "> " << f.name << ";\n";
      } else if (f.array.rfind("[<=", 0) == 0) {
        body << "        sequence<" << t << ", " << f.array.substr(3, f.array.size() - 4) << "> " << f.name << ";\n";
      } else {
        body << "        " << t << " " << f.name << f.array << ";\n";
      }
    }
    out << "      struct " << s.name << "_ {\n" << body.str() << "      };\n";
    visiting.erase(s.name);
    done.insert(s.name);
  };
  for (const auto& [name, s] : specs) emit(s);
  out << "    };\n  };\n};\n";
  return out.str();
}

}  // namespace rotorguard::ros2_msgs
