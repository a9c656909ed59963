// The ARFF export read back by a strict ARFF reader (the grammar of WEKA's
// ArffLoader, minus what we never write: dates, relational and sparse data), and
// compared value by value with the CSV export of the same recording.
#include <gtest/gtest.h>

#include <optional>
#include <regex>

#include "export/exporter.hpp"
#include "process.hpp"
#include "test_recording.hpp"

namespace rotorguard::exporter::testing {
namespace {

using rotorguard::testing::TempDir;

struct Attribute {
  std::string name;
  ColumnType type = ColumnType::kNumeric;
  std::vector<std::string> values;
};

struct Arff {
  std::string relation;
  std::vector<Attribute> attributes;
  std::vector<std::vector<std::optional<std::string>>> rows;  // nullopt: ?
};

class ArffError : public std::runtime_error {
 public:
  ArffError(std::size_t line, const std::string& what)
      : std::runtime_error("line " + std::to_string(line) + ": " + what) {}
};

// One line of an ARFF file, token by token.
class Line {
 public:
  Line(const std::string& s, std::size_t number) : s_(s), n_(number) {}

  void skip_space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t')) ++i_;
  }
  bool at_end() {
    skip_space();
    return i_ == s_.size();
  }
  bool peek(char c) {
    skip_space();
    return i_ < s_.size() && s_[i_] == c;
  }
  void expect(char c) {
    if (!peek(c)) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  // A word or a quoted string; *quoted tells which.
  std::string token(bool* quoted = nullptr) {
    skip_space();
    if (i_ == s_.size()) fail("expected a value");
    const char q = s_[i_];
    if (quoted) *quoted = q == '\'' || q == '"';
    if (q == '\'' || q == '"') return quoted_string(q);
    std::string out;
    while (i_ < s_.size() && std::string(" \t,{}").find(s_[i_]) == std::string::npos) {
      if (std::string("'\"%\\").find(s_[i_]) != std::string::npos) fail("unquoted value holds a quote, % or \\");
      out.push_back(s_[i_++]);
    }
    if (out.empty()) fail("empty unquoted value");
    return out;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw ArffError(n_, what + " at column " + std::to_string(i_ + 1) + " of: " + s_);
  }

 private:
  std::string quoted_string(char q) {
    std::string out;
    for (++i_;; ++i_) {
      if (i_ >= s_.size()) fail("unterminated quote");
      const char c = s_[i_];
      if (c == q) {
        ++i_;
        return out;
      }
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (++i_ >= s_.size()) fail("backslash at the end of the line");
      switch (s_[i_]) {
        case '\\': out.push_back('\\'); break;
        case '\'': out.push_back('\''); break;
        case '"': out.push_back('"'); break;
        case '%': out.push_back('%'); break;
        case 't': out.push_back('\t'); break;
        case 'n': out.push_back('\n'); break;
        case 'r': out.push_back('\r'); break;
        case 'u':
          if (s_.compare(i_, 5, "u001E") != 0) fail("unknown escape");
          out.push_back('\x1e');
          i_ += 4;
          break;
        default: fail("unknown escape");
      }
    }
  }
  const std::string& s_;
  std::size_t n_;
  std::size_t i_ = 0;
};

bool iequals(const std::string& a, const char* b) {
  const std::string lower = [&] {
    std::string s = a;
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  }();
  return lower == b;
}

bool is_number(const std::string& s) {
  static const std::regex number(R"([+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?)");
  return std::regex_match(s, number);
}

Arff read_arff(const std::string& text) {
  Arff a;
  enum { kRelation, kAttributes, kData } state = kRelation;
  std::size_t n = 0, pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) throw ArffError(n + 1, "last line not ended by a newline");
    const std::string s = text.substr(pos, eol - pos);
    pos = eol + 1;
    Line line(s, ++n);
    if (s.find('\r') != std::string::npos) line.fail("carriage return");
    if (line.at_end() || line.peek('%')) continue;  // blank or comment
    if (state == kData) {
      std::vector<std::optional<std::string>> row;
      for (std::size_t i = 0;; ++i) {
        if (i >= a.attributes.size()) line.fail("more values than attributes");
        bool quoted = false;
        const std::string v = line.token(&quoted);
        const Attribute& at = a.attributes[i];
        if (!quoted && v == "?") {
          row.emplace_back();
        } else {
          if (at.type == ColumnType::kNumeric && (quoted || !is_number(v))) line.fail("not a number: " + v);
          if (at.type == ColumnType::kNominal &&
              std::find(at.values.begin(), at.values.end(), v) == at.values.end()) {
            line.fail("'" + v + "' is not declared for " + at.name);
          }
          row.emplace_back(v);
        }
        if (line.at_end()) break;
        line.expect(',');
      }
      if (row.size() != a.attributes.size()) line.fail("fewer values than attributes");
      a.rows.push_back(std::move(row));
      continue;
    }
    const std::string keyword = line.token();
    if (state == kRelation) {
      if (!iequals(keyword, "@relation")) line.fail("expected @relation");
      a.relation = line.token();
      if (!line.at_end()) line.fail("junk after the relation name");
      state = kAttributes;
    } else if (iequals(keyword, "@data")) {
      if (a.attributes.empty()) line.fail("@data before any @attribute");
      if (!line.at_end()) line.fail("junk after @data");
      state = kData;
    } else if (iequals(keyword, "@attribute")) {
      Attribute at;
      at.name = line.token();
      for (const Attribute& other : a.attributes) {
        if (other.name == at.name) line.fail("attribute " + at.name + " declared twice");
      }
      if (line.peek('{')) {
        line.expect('{');
        at.type = ColumnType::kNominal;
        for (;;) {
          at.values.push_back(line.token());
          if (line.peek('}')) break;
          line.expect(',');
        }
        line.expect('}');
      } else {
        const std::string type = line.token();
        if (iequals(type, "numeric") || iequals(type, "real") || iequals(type, "integer")) at.type = ColumnType::kNumeric;
        else if (iequals(type, "string")) at.type = ColumnType::kString;
        else line.fail("unknown attribute type " + type);
      }
      if (!line.at_end()) line.fail("junk after the attribute type");
      a.attributes.push_back(std::move(at));
    } else {
      line.fail("expected @attribute or @data");
    }
  }
  if (state != kData) throw ArffError(n, "no @data section");
  return a;
}

std::string export_to(const std::string& rec, const std::string& out, Format f, Schema s) {
  Options o;
  o.in = rec;
  o.out = out;
  o.format = f;
  o.schema = s;
  export_recording(o);
  return out;
}

TEST(StrictArffReader, RejectsWhatWekaWouldNot) {
  const std::string head = "@relation r\n@attribute x numeric\n@attribute c {a,'b c'}\n@data\n";
  EXPECT_NO_THROW(read_arff(head + "1.5,'b c'\n?,a\n"));
  for (const char* bad : {"1,a,\n", "1\n", "1,a,2\n", "1x,a\n", "1,d\n", "1,b c\n", "1,'b c\n", "'1',a\n",
                          "nan,a\n", "1,a"}) {
    EXPECT_THROW(read_arff(head + bad), ArffError) << bad;
  }
  EXPECT_THROW(read_arff("@attribute x numeric\n@data\n"), ArffError);
  EXPECT_THROW(read_arff("@relation r\n@attribute x date\n@data\n"), ArffError);
  EXPECT_THROW(read_arff("@relation r\n@attribute x numeric\n@attribute x numeric\n@data\n"), ArffError);
}

class ArffExport : public ::testing::TestWithParam<Schema> {
 protected:
  TempDir dir_;
};

TEST_P(ArffExport, ReadsBackStrictlyWithTheCsvValues) {
  const Schema schema = GetParam();
  const std::string rec = make_recording(dir_.path("run.sqlite"));
  const std::string text = slurp(export_to(rec, dir_.path("x.arff"), Format::kArff, schema));
  const Table csv = read_csv(export_to(rec, dir_.path("x.csv"), Format::kCsv, schema));

  const Arff a = read_arff(text);
  EXPECT_EQ(a.relation, std::string("rotorguard-") + schema_name(schema));
  const std::vector<Column> cols = columns(schema);
  ASSERT_EQ(a.attributes.size(), cols.size());
  for (std::size_t i = 0; i < cols.size(); ++i) {
    EXPECT_EQ(a.attributes[i].name, cols[i].name);
    EXPECT_EQ(a.attributes[i].type, cols[i].type) << cols[i].name;
    if (cols[i].name == "rotors_condition" || cols[i].name == "label") {
      EXPECT_EQ(a.attributes[i].values, all_labels());
      EXPECT_EQ(a.attributes[i].values.size(), 21u);
    }
  }
  EXPECT_EQ(csv.header, column_names(schema));
  ASSERT_EQ(a.rows.size(), csv.rows.size());
  ASSERT_EQ(a.rows.size(), 26u);
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const std::optional<std::string>& v = a.rows[r][c];
      EXPECT_EQ(v.value_or(""), csv.rows[r][c]) << "row " << r << " " << cols[c].name;
      if (v && cols[c].type == ColumnType::kNumeric) {
        EXPECT_EQ(to_double(*v), to_double(csv.rows[r][c]));
      }
    }
  }
  EXPECT_NE(text.find(std::string(",'rotor 2 failure'") + (schema == Schema::kPaper ? "\n" : ",")), std::string::npos);
  EXPECT_NE(text.find("@attribute " + std::string(schema == Schema::kPaper ? "rotors_condition" : "label") +
                      " {hover,'rotor 1 stabilize','rotor 1 abrupt',"),
            std::string::npos);
  if (schema == Schema::kFull) {
    EXPECT_NE(text.find(",'it\\'s, \\\"odd\\\" 100\\%',crashed\n"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Schemas, ArffExport, ::testing::Values(Schema::kPaper, Schema::kFull),
                         [](const ::testing::TestParamInfo<Schema>& p) { return schema_name(p.param); });

}  // namespace
}  // namespace rotorguard::exporter::testing
