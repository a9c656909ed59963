#include "recording/recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace rg = rotorguard;
using rotorguard::recording::RecordingWriter;

namespace {

std::string temp_path(const char* name) {
  const auto p = std::filesystem::temp_directory_path() / (std::string("rotorguard_recording_") + name + "_" +
                                                           std::to_string(::getpid()) + ".sqlite");
  std::filesystem::remove(p);
  return p.string();
}

void remove_db(const std::string& p) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(p + suffix);
}

rg::RecordBatch batch(std::uint64_t step, std::uint32_t vehicles) {
  rg::RecordBatch b;
  b.plant_id(7);
  b.step(step);
  b.stamp_ns(step * 4000000);
  for (std::uint32_t v = 1; v <= vehicles; ++v) {
    for (int k = 0; k < 2; ++k) {
      rg::ImuSample s;
      s.vehicle_id(v);
      s.seq(step * 2 + k);
      s.stamp_ns(step * 4000000 - 2000000 * (1 - k));
      s.gyro({0.1 * v, 0.2, 0.3 + step});
      s.specific_force({0.0, 0.0, -9.81});
      b.imu().push_back(s);
      rg::GroundTruth t;
      t.vehicle_id(v);
      t.seq(s.seq());
      t.stamp_ns(s.stamp_ns());
      t.condition(step >= 5 ? rg::CONDITION_FAILURE : rg::CONDITION_HOVER);
      t.rotor(step >= 5 ? 2 : 0);
      t.severity(step >= 5 ? 1.0 : 0.0);
      b.truth().push_back(t);
    }
    rg::VehicleState st;
    st.vehicle_id(v);
    st.stamp_ns(b.stamp_ns());
    st.position({1.0 * v, 2.0, -3.0});
    st.attitude({1, 0, 0, 0});
    st.phase(rg::PHASE_AIRBORNE);
    st.battery_voltage(12.1);
    b.states().push_back(st);
    rg::MotorCommand c;
    c.vehicle_id(v);
    c.stamp_ns(b.stamp_ns() - 4000000);
    c.command({0.5, 0.5, 0.5, 0.5});
    b.commands().push_back(c);
  }
  return b;
}

std::int64_t count(SQLite::Database& db, const std::string& table) {
  return db.execAndGet("SELECT count(*) FROM " + table).getInt64();
}

}  // namespace

TEST(Recording, WritesEveryRowAndReadsBack) {
  const std::string path = temp_path("rows");
  {
    RecordingWriter w(path);
    rg::FlightInfo f;
    f.vehicle_id(1);
    f.model("iris");
    f.payload(0.25);
    f.wind_speed(3.0);
    w.add(f);
    rg::FaultCommand fc;
    fc.vehicle_id(1);
    fc.event_id(0);
    fc.condition(rg::CONDITION_LOSS_SIGNAL);
    fc.rotor(3);
    fc.onset_ns(20000000);
    w.add(fc);
    for (std::uint64_t s = 0; s < 10; ++s) {
      w.add(batch(s, 2));
      if (s % 3 == 2) w.commit();
    }
    rg::VehicleEvent e;
    e.vehicle_id(2);
    e.kind(rg::EVENT_CRASHED);
    e.stamp_ns(40000000);
    w.add(e);
    w.close();
    EXPECT_EQ(w.rows().imu, 40u);
  }
  auto db = rotorguard::recording::open_recording(path);
  EXPECT_EQ(count(*db, "imu"), 40);
  EXPECT_EQ(count(*db, "ground_truth"), 40);
  EXPECT_EQ(count(*db, "state"), 20);
  EXPECT_EQ(count(*db, "motor_command"), 20);
  EXPECT_EQ(db->execAndGet("SELECT sum(imu) FROM commits").getInt64(), 40);
  EXPECT_EQ(db->execAndGet("SELECT label FROM flights WHERE flight=1").getString(), "rotor 3 loss signal");
  EXPECT_EQ(db->execAndGet("SELECT payload FROM flights WHERE flight=1").getDouble(), 0.25);
  EXPECT_EQ(db->execAndGet("SELECT outcome FROM flights WHERE flight=2").getString(), "crashed");
  EXPECT_EQ(db->execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
  EXPECT_EQ(db->execAndGet("SELECT count(*) FROM ground_truth WHERE condition='failure' AND rotor=2").getInt64(), 20);
  EXPECT_DOUBLE_EQ(db->execAndGet("SELECT gyro_z FROM imu WHERE flight=2 AND seq=19").getDouble(), 9.3);
  EXPECT_EQ(db->execAndGet("PRAGMA integrity_check").getString(), "ok");
  db.reset();
  remove_db(path);
}

TEST(Recording, RefusesToOverwrite) {
  const std::string path = temp_path("exists");
  { RecordingWriter w(path); }
  try {
    RecordingWriter again(path);
    FAIL() << "an existing recording was opened for writing";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exists"), std::string::npos) << e.what();
  }
  remove_db(path);
}

TEST(Recording, UncommittedRowsAreNotInTheFileCommittedOnesAre) {
  const std::string path = temp_path("partial");
  auto w = std::make_unique<RecordingWriter>(path);
  w->add(batch(0, 1));
  w->commit();
  w->add(batch(1, 1));  // never committed
  // Read while the writer is still open (another process would see the same).
  {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    EXPECT_EQ(count(db, "imu"), 2);
    EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "0");
  }
  w.reset();  // closes: commits the rest
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  EXPECT_EQ(count(db, "imu"), 4);
  remove_db(path);
}

TEST(Recording, OpenRefusesWhatIsNotARecording) {
  EXPECT_THROW(rotorguard::recording::open_recording("/nonexistent/x.sqlite"), std::runtime_error);
  const std::string path = temp_path("plain");
  { SQLite::Database db(path, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE); db.exec("CREATE TABLE t(x)"); }
  try {
    rotorguard::recording::open_recording(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a rotorguard recording"), std::string::npos) << e.what();
  }
  remove_db(path);
}

TEST(Recording, AbandonKeepsExactlyTheCommittedTransactions) {
  const std::string path = temp_path("abandon");
  {
    RecordingWriter w(path);
    w.add(batch(0, 2));
    w.commit();
    w.add(batch(1, 2));  // e.g. the batch during which the disk filled up
    w.abandon();
  }  // the destructor must not commit it either
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  EXPECT_EQ(count(db, "imu"), 4);
  EXPECT_EQ(db.execAndGet("SELECT sum(imu) FROM commits").getInt64(), 4);
  EXPECT_EQ(db.execAndGet("PRAGMA integrity_check").getString(), "ok");
  remove_db(path);
}
