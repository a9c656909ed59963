// The report: index.html and every SVG it references exist and are well-formed
// XML; the SVG helpers (escaping, ticks, downsampling) and the XML check itself.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "evaluate/report.hpp"
#include "evaluate/svg.hpp"
#include "helpers.hpp"
#include "process.hpp"

namespace rotorguard::evaluate::testing {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(XmlCheck, AcceptsAndRejects) {
  EXPECT_EQ(xml_error("<?xml version=\"1.0\"?>\n<svg a=\"1\"><g><text>a &amp; b &#960;</text></g><rect/></svg>\n"), "");
  EXPECT_NE(xml_error("<svg><g></svg>"), "");
  EXPECT_NE(xml_error("<svg></svg><svg></svg>"), "");
  EXPECT_NE(xml_error("<svg a=1></svg>"), "");
  EXPECT_NE(xml_error("<svg a=\"1\" a=\"2\"></svg>"), "");
  EXPECT_NE(xml_error("<svg><text>a & b</text></svg>"), "");
  EXPECT_NE(xml_error("<svg><text>a &nbsp; b</text></svg>"), "");
  EXPECT_NE(xml_error("<svg a=\"<\"></svg>"), "");
  EXPECT_NE(xml_error("<svg>"), "");
  EXPECT_NE(xml_error(""), "");
}

TEST(Svg, EscapeTicksDownsample) {
  EXPECT_EQ(svg::escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
  EXPECT_EQ(svg::num(-0.0001, 2), "0.00");
  EXPECT_EQ(svg::mix("#000000", "#ffffff", 0.5), "#808080");

  const svg::Ticks t = svg::nice_ticks(0, 1, 5);
  EXPECT_EQ(t.values.front(), 0.0);
  EXPECT_NEAR(t.values.back(), 1.0, 1e-12);
  EXPECT_EQ(t.decimals, 1);
  const svg::Ticks big = svg::nice_ticks(-3.7, 12.2, 6);
  EXPECT_GE(big.values.front(), -3.7);
  EXPECT_LE(big.values.back(), 12.2);
  EXPECT_GE(big.values.size(), 4u);

  std::vector<double> y(100000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::sin(i * 0.01);
  y[54321] = 50;  // a spike survives
  y[777] = -50;
  const std::vector<std::size_t> idx = svg::downsample_minmax(y, svg::kMaxLinePoints);
  EXPECT_LE(idx.size(), svg::kMaxLinePoints);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_NE(std::find(idx.begin(), idx.end(), 54321u), idx.end());
  EXPECT_NE(std::find(idx.begin(), idx.end(), 777u), idx.end());
  EXPECT_EQ(svg::downsample_minmax({1, 2, 3}, 2000).size(), 3u);
}

// Predictions over a few flights of each kind, and one long timeline.
struct Fixture {
  Metrics metrics;
  std::vector<Timeline> timelines;
};

Fixture make_fixture() {
  std::vector<WindowPrediction> w;
  std::vector<FlightSummary> flights;
  std::uint32_t id = 0;
  for (int rotor = 1; rotor <= kRotors; ++rotor) {
    for (int c = 1; c <= kFaultConditions; ++c) {
      const int label = label_of(rotor, c);
      ++id;
      const double delay = 40.0 * c + 10 * rotor;
      add_windows(w, id, 0, 3000, 10, [&](double t) { return t >= 1000 ? label : 0; },
                  [&](double t) { return t >= 1000 + delay ? label : (t >= 1000 ? label_of(rotor % 4 + 1, c) : 0); });
      flights.push_back(fault_flight(id, label, 1.0, 0.2 * c, 3.0, 3.0 * rotor));
    }
  }
  for (int k = 0; k < 4; ++k) {
    ++id;
    add_windows(w, id, 0, 3000, 10, [](double) { return 0; },
                [k](double t) { return t > 500 && t < 700 + 100 * k ? label_of(1, 3) : 0; });
    flights.push_back(nominal_flight(id, 3600, 5.0 * k));
  }
  Fixture f;
  f.metrics = compute_metrics(w, flights, {});

  Timeline tl;
  tl.flight = 3;
  tl.title = "flight 3: rotor 1 destabilize <severity 0.6> & more";
  const int n = 50000;  // 100 s at 500 Hz: more than a line may hold
  for (int i = 0; i < n; ++i) {
    const double t = i * 0.002;
    tl.t_s.push_back(t);
    std::array<float, 6> s{};
    for (int a = 0; a < 3; ++a) s[a] = static_cast<float>(0.1 * std::sin(t * (a + 1)) + (t > 60 ? 0.3 * std::sin(t * 80) : 0));
    s[5] = -9.81f + static_cast<float>(0.2 * std::cos(t * 3));
    tl.imu.push_back(s);
  }
  for (int i = 0; i < 10000; ++i) {
    const double t = i * 0.01;
    tl.window_t_s.push_back(t);
    tl.truth.push_back(t >= 60 ? label_of(1, 3) : 0);
    const int p = t >= 61 ? label_of(1, 3) : (t >= 60 ? label_of(2, 3) : (i % 997 == 0 ? label_of(4, 5) : 0));
    tl.predicted.push_back(p);
    tl.margin.push_back(static_cast<float>(0.5 + 0.5 * std::sin(t)));
  }
  tl.onset_s = 60;
  f.timelines.push_back(tl);
  Timeline nominal;  // a nominal flight with few samples
  nominal.flight = 25;
  nominal.t_s = {0, 0.5, 1};
  nominal.imu = {std::array<float, 6>{}, std::array<float, 6>{}, std::array<float, 6>{}};
  nominal.window_t_s = {0.5, 1};
  nominal.truth = {0, 0};
  nominal.predicted = {0, 1};
  nominal.margin = {0.9f, 0.1f};
  f.timelines.push_back(nominal);
  return f;
}

// The values of every ` name="..."` attribute in doc (std::regex recurses per
// character: too deep for long point lists).
std::vector<std::string> attribute_values(const std::string& doc, const std::string& name) {
  std::vector<std::string> values;
  const std::string key = " " + name + "=\"";
  for (std::size_t at = doc.find(key); at != std::string::npos; at = doc.find(key, at + 1)) {
    const std::size_t from = at + key.size(), to = doc.find('"', from);
    if (to == std::string::npos) break;
    values.push_back(doc.substr(from, to - from));
  }
  return values;
}

std::vector<std::string> referenced_files(const std::string& html) {
  std::vector<std::string> files = attribute_values(html, "src");
  for (const std::string& href : attribute_values(html, "href")) files.push_back(href);
  return files;
}

TEST(Report, WritesIndexAndWellFormedSvgs) {
  rotorguard::testing::TempDir dir;
  const Fixture f = make_fixture();
  ReportInfo info;
  info.model = "cnn1d-v3.onnx";
  info.data = "test.sqlite";
  info.split = "test";
  info.date = "2024-05-01T12:00:00Z";
  info.command_line = "rotorguard-eval --model cnn1d-v3.onnx --data test.sqlite --filter 'a<b && c'";
  const std::string out = dir.path("report/nested");
  write_report(f.metrics, f.timelines, info, out);

  const std::string html = slurp(out + "/index.html");
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  for (const std::string& s : {info.model, info.data, info.date, std::string("rotorguard-eval --model"),
                               std::string("--filter &apos;a&lt;b &amp;&amp; c&apos;")}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  EXPECT_EQ(html.find("http://"), std::string::npos);  // nothing external
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);

  const std::vector<std::string> files = referenced_files(html);
  for (const char* expected : {"confusion_6.svg", "confusion_21.svg", "roc_6.svg", "roc_21.svg", "latency.svg",
                               "latency_severity.svg", "false_alarms.svg", "timeline_3.svg", "timeline_25.svg"}) {
    EXPECT_NE(std::find(files.begin(), files.end(), expected), files.end()) << expected;
  }
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    EXPECT_EQ(file.find('/'), std::string::npos);  // inside the report directory
    ASSERT_TRUE(fs::exists(out + "/" + file));
    const std::string svg = slurp(out + "/" + file);
    EXPECT_EQ(xml_error(svg), "");
    EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
    // No line holds more than kMaxLinePoints points.
    for (const std::string& p : attribute_values(svg, "points")) {
      EXPECT_LE(static_cast<std::size_t>(std::count(p.begin(), p.end(), ' ')) + 1, svg::kMaxLinePoints);
    }
  }
  // The timeline's title is escaped into its SVG.
  EXPECT_NE(slurp(out + "/timeline_3.svg").find("&lt;severity 0.6&gt; &amp; more"), std::string::npos);
}

TEST(Report, EmptyMetricsStillWellFormed) {
  rotorguard::testing::TempDir dir;
  Timeline empty;  // no samples, no windows
  empty.flight = 7;
  write_report(compute_metrics({}, {}, {}), {empty}, ReportInfo{}, dir.path("r"));
  const std::string html = slurp(dir.path("r/index.html"));
  const std::vector<std::string> files = referenced_files(html);
  EXPECT_NE(std::find(files.begin(), files.end(), "timeline_7.svg"), files.end());
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    EXPECT_EQ(xml_error(slurp(dir.path("r/" + file))), "");
  }
  // No date given: now, in UTC.
  const std::size_t at = html.find("<th>date</th><td>");
  ASSERT_NE(at, std::string::npos);
  const std::string date = html.substr(at + 17, 20);
  EXPECT_TRUE(std::regex_match(date, std::regex(R"(20\d\d-\d\d-\d\dT\d\d:\d\d:\d\dZ)"))) << date;
}

TEST(Report, UnwritableDirectoryThrows) {
  rotorguard::testing::TempDir dir;
  const std::string file = dir.file("not-a-dir", "x");
  EXPECT_THROW(write_report(compute_metrics({}, {}, {}), {}, ReportInfo{}, file), std::runtime_error);
}

}  // namespace
}  // namespace rotorguard::evaluate::testing
