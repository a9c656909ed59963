// rotorguard-campaign end to end: a small spec flown with the real services (an
// injector drawing the scenario, a recorder, three plant+controller pairs of two
// vehicles in two waves), and again in two plants of three: the same recording.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <cmath>
#include <functional>
#include <map>

#include <set>

#include "dataset/dataset.hpp"
#include "dynamics/vehicle_family.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "recording/streams.hpp"

namespace rotorguard::testing {
namespace {

std::string spec_yaml() {
  return "name: small\nflights: 6\nduration: 6.0\n"
         "labels: {hover: 1, stabilize: 1, abrupt: 1, destabilize: 1, loss_signal: 1, failure: 1}\n"
         "fault: {onset: [2.0, 3.0], severity: {abrupt: [0.2, 0.3], loss_signal: [0.1, 0.2]}}\n"
         "gain_switch: {probability: 0.5, file: " + source("config/gains/paper_table2.yaml") + ", at: [1.0, 2.0]}\n"
         "wind:\n  speed: [1.0, 5.0]\n  turbulence_w20: [2.0, 6.0]\n"
         "  gusts: {probability: 1.0, at: [3.0, 4.0], amplitude: [2.0, 4.0], duration: [0.5, 1.0]}\n"
         "  change: {probability: 1.0, at: [4.0, 5.0]}\n"
         "payload: [0.0, 0.4]\nstart_altitude: 10.0\n"
         "mission: {kinds: {hover: 1, random: 1}, speed: [1.0, 2.0], waypoints: 3}\n";
}

// Four 5 s flights of the vehicle family, an abrupt fault on two, a payload.
std::string family_spec_yaml() {
  return "name: fam\nflights: 4\nduration: 5.0\nvehicle_family: " + source("config/vehicles/quadx-family.yaml") +
         "\nlabels: {hover: 1, stabilize: 0, abrupt: 1, destabilize: 0, loss_signal: 0, failure: 0}\n"
         "fault: {onset: [3.0, 4.0], severity: {abrupt: [0.2, 0.3]}}\npayload: [0.2, 0.2]\n"
         "mission: {kinds: {hover: 1, random: 0}, altitude: [3.0, 4.0]}\n";
}

struct CampaignRun {
  ExitStatus status;
  std::string log;
};

CampaignRun fly(const TempDir& dir, const std::string& spec, const std::string& out, int domain,
                const std::string& jobs, const std::string& per_plant, const std::string& shard = "1/1",
                const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{bin("rotorguard-campaign"), "--preset", spec, "--seed", "5", "--out", out, "--jobs", jobs,
                                "--vehicles-per-plant", per_plant, "--domain", std::to_string(domain), "--no-progress",
                                "--work-dir", dir.path("work-" + std::to_string(domain)), "--shard", shard};
  args.insert(args.end(), extra.begin(), extra.end());
  Child c(args, dir.path("campaign-" + std::to_string(domain) + ".log"));
  CampaignRun r;
  r.status = c.wait(std::chrono::seconds(240));
  r.log = c.log();
  return r;
}

// A digest of every IMU sample, in order: equal digests mean equal streams.
std::size_t imu_digest(SQLite::Database& db) {
  SQLite::Statement q(db, "SELECT flight, seq, stamp_ns, gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z FROM imu "
                          "ORDER BY flight, seq");
  std::size_t h = 0;
  while (q.executeStep()) {
    for (int i = 0; i < 9; ++i) {
      const std::size_t v = i < 3 ? std::hash<long long>{}(q.getColumn(i).getInt64())
                                  : std::hash<double>{}(q.getColumn(i).getDouble());
      h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    }
  }
  return h;
}

TEST(Campaign, SmallSpecFliesEveryFlightIntoOneRecordingAndRepeatsBitForBit) {
  TempDir dir;
  const std::string spec = dir.file("small.yaml", spec_yaml());
  const std::string a = dir.path("a.sqlite"), b = dir.path("b.sqlite");
  const CampaignRun first = fly(dir, spec, a, 58, "2", "2");  // three plants, in two waves
  ASSERT_EQ(first.status.code, 0) << first.log;
  EXPECT_NE(first.log.find("6 flights"), std::string::npos) << first.log;

  SQLite::Database db(a, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  EXPECT_EQ(db.execAndGet("PRAGMA integrity_check").getString(), "ok");
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM flights WHERE model='iris'").getInt(), 6);
  EXPECT_EQ(db.execAndGet("SELECT count(DISTINCT plant_id) FROM flights").getInt(), 3);
  EXPECT_EQ(db.execAndGet("SELECT count(DISTINCT label) FROM flights").getInt(), 6);  // one per condition
  // The label the campaign planned (the plant's tag) is the label the recording got.
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM flights WHERE tag LIKE '%label=' || label").getInt(), 6);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM wind_changes").getInt(), 6);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM flights WHERE gusts = 1").getInt(), 6);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM flights WHERE scenario = 'small'").getInt(), 6);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM flights WHERE outcome IN ('finished', 'crashed')").getInt(), 6);
  // Every flight flown to its end (or crash) with every IMU sample: 500 Hz.
  SQLite::Statement q(db, "SELECT f.flight, f.end_time, count(i.seq), max(i.seq) FROM flights f JOIN imu i "
                          "ON i.flight = f.flight GROUP BY f.flight");
  int flights = 0;
  while (q.executeStep()) {
    ++flights;
    const double end = q.getColumn(1).getDouble();
    const int n = q.getColumn(2).getInt();
    EXPECT_EQ(q.getColumn(3).getInt() + 1, n) << "flight " << q.getColumn(0).getInt() << ": a hole in its IMU samples";
    EXPECT_NEAR(n, end * 500.0, 2.0) << "flight " << q.getColumn(0).getInt();
  }
  EXPECT_EQ(flights, 6);
  // Labels change on the IMU sample of the onset: the first faulty sample is the
  // first one at or after the fault's onset.
  SQLite::Statement on(db, "SELECT fa.flight, fa.onset, (SELECT min(stamp_ns) FROM ground_truth g WHERE "
                           "g.flight = fa.flight AND g.condition != 'hover') FROM faults fa");
  int faults = 0;
  while (on.executeStep()) {
    ++faults;
    const double onset = on.getColumn(1).getDouble();
    if (on.getColumn(2).isNull()) continue;  // crashed before its onset
    const double first_faulty = static_cast<double>(on.getColumn(2).getInt64()) * 1e-9;
    EXPECT_GE(first_faulty, onset - 1e-9);
    EXPECT_LT(first_faulty, onset + 0.002 + 1e-9) << "flight " << on.getColumn(0).getInt();
  }
  EXPECT_EQ(faults, 5);

  // The same spec and seed flown by two plants of three at once: every flight is
  // the same (a vehicle's streams and start do not depend on its plant).
  const CampaignRun second = fly(dir, spec, b, 59, "2", "3");
  ASSERT_EQ(second.status.code, 0) << second.log;
  SQLite::Database db2(b, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db2);
  EXPECT_EQ(db2.execAndGet("SELECT count(DISTINCT plant_id) FROM flights").getInt(), 2);
  EXPECT_EQ(imu_digest(db), imu_digest(db2)) << "same spec and seed, different IMU streams";
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM state").getInt(), db2.execAndGet("SELECT count(*) FROM state").getInt());
}

// A family campaign: each flight's drawn vehicle flies (the plant's and the
// controller's), is recorded with the flight (meta "flight N vehicle"), and is
// the draw the family gives for the seed and the vehicle id; a second run is
// the same recording.
TEST(Campaign, AFamilyCampaignFliesAndRecordsEachFlightsOwnVehicle) {
  TempDir dir;
  const std::string spec = dir.file("family.yaml", family_spec_yaml());
  const std::string a = dir.path("a.sqlite"), b = dir.path("b.sqlite");
  const CampaignRun first = fly(dir, spec, a, 57, "2", "2");
  ASSERT_EQ(first.status.code, 0) << first.log;
  const dynamics::VehicleFamily family = dynamics::load_vehicle_family(source("config/vehicles/quadx-family.yaml"));
  SQLite::Database db(a, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  SQLite::Statement q(db, "SELECT f.flight, f.mass, f.payload, f.model, f.outcome, m.value, "
                          "(SELECT min(position_d) FROM state s WHERE s.flight = f.flight) FROM flights f "
                          "JOIN meta m ON m.key = 'flight ' || f.flight || ' vehicle' ORDER BY f.flight");
  int n = 0;
  std::set<double> masses;
  while (q.executeStep()) {
    const auto id = static_cast<std::uint32_t>(q.getColumn(0).getInt());
    SCOPED_TRACE("flight " + std::to_string(id));
    const dynamics::DrawnVehicle want = dynamics::draw_vehicle(family, 5, id);
    const std::string file = dir.file("v" + std::to_string(id) + ".yaml", q.getColumn(5).getString());
    const dynamics::VehicleParams got = dynamics::load_vehicle(file);
    EXPECT_EQ(got.mass, want.params.mass);
    EXPECT_EQ(got.thrust_constant, want.params.thrust_constant);
    EXPECT_EQ(q.getColumn(3).getString(), want.params.name);
    // Payload 0.2 kg for the Iris's 1.5, scaled to the drawn mass; the plant flew both.
    EXPECT_NEAR(q.getColumn(2).getDouble(), 0.2 * want.params.mass / 1.5, 1e-12);
    EXPECT_NEAR(q.getColumn(1).getDouble(), want.params.mass + q.getColumn(2).getDouble(), 1e-9);
    EXPECT_EQ(q.getColumn(4).getString(), "finished");
    EXPECT_LT(q.getColumn(6).getDouble(), -2.0) << "it climbed";
    masses.insert(got.mass);
    ++n;
  }
  EXPECT_EQ(n, 4);
  EXPECT_EQ(masses.size(), 4u);
  const CampaignRun second = fly(dir, spec, b, 56, "1", "4");
  ASSERT_EQ(second.status.code, 0) << second.log;
  SQLite::Database db2(b, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db2);
  EXPECT_EQ(imu_digest(db), imu_digest(db2)) << "same family, spec and seed, different IMU streams";
}

// rotorguard-campaign --vehicle: the same family spec on one vehicle file
// (heavier than the Iris): every flight on it, no family draw, its payload and
// the injector's fault forces scaled to it from the family's base (the Iris).
TEST(Campaign, OneVehicleFileFliesThePresetScaledToIt) {
  TempDir dir;
  const std::string spec = dir.file("family.yaml", family_spec_yaml());
  dynamics::VehicleParams heavy = dynamics::load_vehicle(source("config/vehicles/iris.yaml"));
  heavy.name = "heavy";
  heavy.mass = 2.4;
  const std::string vehicle = dir.file("heavy.yaml", dynamics::vehicle_yaml(heavy, ""));
  const std::string a = dir.path("family.sqlite"), b = dir.path("heavy.sqlite");
  ASSERT_EQ(fly(dir, spec, a, 66, "2", "2").status.code, 0);
  const CampaignRun on = fly(dir, spec, b, 67, "2", "2", "1/1", {"--vehicle", vehicle});
  ASSERT_EQ(on.status.code, 0) << on.log;
  EXPECT_NE(on.log.find("on " + vehicle), std::string::npos) << on.log;
  const dynamics::VehicleFamily family = dynamics::load_vehicle_family(source("config/vehicles/quadx-family.yaml"));
  SQLite::Database db(b, SQLite::OPEN_READONLY);
  SQLite::Statement q(db, "SELECT flight, mass, payload, model, outcome FROM flights ORDER BY flight");
  int n = 0;
  while (q.executeStep()) {
    SCOPED_TRACE("flight " + q.getColumn(0).getString());
    EXPECT_EQ(q.getColumn(3).getString(), "heavy");
    EXPECT_NEAR(q.getColumn(2).getDouble(), 0.2 * 2.4 / 1.5, 1e-12);
    EXPECT_NEAR(q.getColumn(1).getDouble(), 2.4 + 0.2 * 2.4 / 1.5, 1e-9);
    EXPECT_EQ(q.getColumn(4).getString(), "finished");
    ++n;
  }
  EXPECT_EQ(n, 4);
  // The vehicle each flight flew, as recorded with it: the one file.
  SQLite::Statement m(db, "SELECT key, value FROM meta WHERE key LIKE 'flight % vehicle'");
  int recorded = 0;
  while (m.executeStep()) {
    const dynamics::VehicleParams flown = dynamics::load_vehicle(dir.file("flown.yaml", m.getColumn(1).getString()));
    EXPECT_EQ(flown.name, "heavy") << m.getColumn(0).getString();
    EXPECT_EQ(flown.mass, 2.4) << m.getColumn(0).getString();
    ++recorded;
  }
  EXPECT_EQ(recorded, 4);
  // The abrupt flights' struck-blade force: the family run's scaled by its
  // drawn vehicle, this one's by the heavy one, from one draw.
  SQLite::Database fam(a, SQLite::OPEN_READONLY);
  SQLite::Statement f(db, "SELECT flight, vibration_force FROM faults WHERE condition = 'abrupt'");
  int abrupt = 0;
  while (f.executeStep()) {
    const auto id = static_cast<std::uint32_t>(f.getColumn(0).getInt());
    SQLite::Statement g(fam, "SELECT vibration_force FROM faults WHERE flight = ? AND condition = 'abrupt'");
    g.bind(1, static_cast<std::int64_t>(id));
    ASSERT_TRUE(g.executeStep());
    const double drawn = dynamics::draw_vehicle(family, 5, id).params.mass;
    EXPECT_NEAR(f.getColumn(1).getDouble(), g.getColumn(0).getDouble() / drawn * 2.4, 1e-9);
    ++abrupt;
  }
  EXPECT_GE(abrupt, 1);
}

// --flights N flies a copy of the spec with `flights: N`: the same flights,
// the same data fingerprint.
TEST(Campaign, FlightsOverridesTheSpecsCountAsACopyWouldSay) {
  TempDir dir;
  const std::string spec = dir.file("family.yaml", family_spec_yaml());  // 4 flights
  std::string copy_text = family_spec_yaml();
  copy_text.replace(copy_text.find("flights: 4"), 10, "flights: 2");
  const std::string copy = dir.file("family2.yaml", copy_text);
  const std::string a = dir.path("override.sqlite"), b = dir.path("copy.sqlite");
  const CampaignRun over = fly(dir, spec, a, 68, "1", "2", "1/1", {"--flights", "2"});
  ASSERT_EQ(over.status.code, 0) << over.log;
  ASSERT_EQ(fly(dir, copy, b, 69, "1", "2").status.code, 0);
  dataset::WindowSpec w;
  const dataset::Recording ra = dataset::load(a, w), rb = dataset::load(b, w);
  EXPECT_EQ(ra.flights.size(), 2u);
  EXPECT_EQ(dataset::fingerprint(ra), dataset::fingerprint(rb));
  const CampaignRun bad = fly(dir, spec, dir.path("bad.sqlite"), 70, "1", "2", "1/1", {"--flights", "0"});
  EXPECT_NE(bad.status.code, 0);
  EXPECT_NE(bad.log.find("--flights"), std::string::npos) << bad.log;
}

// Three shards of the small campaign, flown apart and merged: the whole
// campaign's recording (the same data fingerprint the trainer records, the
// same IMU, faults and events); a flight in two inputs is refused and leaves
// no file.
TEST(Campaign, ShardsMergedAreTheWholeCampaign) {
  TempDir dir;
  const std::string spec = dir.file("small.yaml", spec_yaml());
  const std::string whole = dir.path("whole.sqlite"), merged = dir.path("merged.sqlite");
  ASSERT_EQ(fly(dir, spec, whole, 55, "2", "3").status.code, 0);
  std::vector<std::string> parts;
  for (int i = 1; i <= 3; ++i) {
    parts.push_back(dir.path("shard-" + std::to_string(i) + ".sqlite"));
    const CampaignRun r = fly(dir, spec, parts.back(), 52 + i, "1", "2", std::to_string(i) + "/3");
    ASSERT_EQ(r.status.code, 0) << r.log;
    EXPECT_NE(r.log.find("2 flights"), std::string::npos) << r.log;
  }
  std::vector<std::string> args = {bin("rotorguard-campaign"), "--out", merged};
  for (const auto& p : parts) args.insert(args.end(), {"--merge", p});
  Child m(args, dir.path("merge.log"));
  ASSERT_EQ(m.wait(std::chrono::seconds(60)).code, 0) << m.log();
  EXPECT_NE(m.log().find("6 flights from 3 recordings"), std::string::npos) << m.log();
  dataset::WindowSpec w;
  w.window = 16;
  EXPECT_EQ(dataset::fingerprint(dataset::load(whole, w)), dataset::fingerprint(dataset::load(merged, w)));
  SQLite::Database a(whole, SQLite::OPEN_READONLY), b(merged, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(a);
  rotorguard::recording::expand_streams(b);
  EXPECT_EQ(imu_digest(a), imu_digest(b));
  for (const char* q : {"SELECT count(*) FROM faults", "SELECT count(*) FROM events", "SELECT count(*) FROM ground_truth",
                        "SELECT count(*) FROM wind_changes", "SELECT count(*) FROM flights WHERE outcome = 'finished'",
                        "SELECT count(*) FROM meta WHERE key LIKE 'flight % vehicle'"}) {
    EXPECT_EQ(a.execAndGet(q).getInt64(), b.execAndGet(q).getInt64()) << q;
  }
  EXPECT_EQ(b.execAndGet("SELECT value FROM meta WHERE key = 'complete'").getString(), "1");
  // Shard 1 twice: refused, naming the flight and both files; no file left.
  const std::string twice = dir.path("twice.sqlite");
  Child t({bin("rotorguard-campaign"), "--out", twice, "--merge", parts[0], "--merge", parts[0]}, dir.path("twice.log"));
  EXPECT_EQ(t.wait(std::chrono::seconds(60)).code, 1);
  EXPECT_NE(t.log().find("is in " + parts[0] + " and " + parts[0]), std::string::npos) << t.log();
  EXPECT_FALSE(std::filesystem::exists(twice));
}

TEST(Campaign, RefusesAnExistingRecording) {
  TempDir dir;
  const std::string out = dir.file("taken.sqlite", "not empty");
  Fleet fleet(dir, 60);
  Child& c = fleet.start("rotorguard-campaign", {"--preset", "paper", "--out", out, "--no-progress"}, "campaign");
  const ExitStatus st = c.wait(std::chrono::seconds(30));
  EXPECT_EQ(st.code, 1);
  EXPECT_NE(c.log().find(out + ": exists"), std::string::npos) << c.log();
  std::ifstream in(out);
  std::string content((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(content, "not empty");  // untouched
}

}  // namespace
}  // namespace rotorguard::testing
