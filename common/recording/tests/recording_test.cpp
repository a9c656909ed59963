#include "recording/recording.hpp"
#include "recording/chunk.hpp"
#include "recording/streams.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace rg = rotorguard;
namespace rec = rotorguard::recording;
using rotorguard::recording::Encoding;
using rotorguard::recording::RecordingWriter;
using rotorguard::recording::Stream;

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
      // Rotor 2 failed from step 5; rotor 4 at 60% (a second fault) from step 7.
      t.rotor_conditions({rg::CONDITION_HOVER, step >= 5 ? rg::CONDITION_FAILURE : rg::CONDITION_HOVER, rg::CONDITION_HOVER,
                          step >= 7 ? rg::CONDITION_ABRUPT : rg::CONDITION_HOVER});
      t.rotor_effectiveness({1.0, step >= 5 ? 0.0 : 1.0, 1.0, step >= 7 ? 0.6 : 1.0});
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

std::int64_t count(SQLite::Database& db, Stream s, std::optional<std::uint32_t> flight = {}) {
  return static_cast<std::int64_t>(rec::count_samples(db, s, flight));
}

// Every behaviour of a recording, in both encodings.
class Recording : public ::testing::TestWithParam<Encoding> {
 protected:
  std::string path(const char* name) const {
    return temp_path((std::string(name) + "_" + rec::encoding_name(GetParam())).c_str());
  }
  // The compact encoding keeps a gyro to 2^-17 rad/s (a half step at most off).
  double gyro_tolerance() const { return GetParam() == Encoding::kRows ? 0.0 : std::ldexp(1.0, -18); }
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Encodings, Recording, ::testing::Values(Encoding::kRows, Encoding::kCompact),
                         [](const auto& p) { return std::string(rec::encoding_name(p.param)); });

TEST_P(Recording, WritesEveryRowAndReadsBack) {
  const std::string path = this->path("rows");
  {
    RecordingWriter w(path, "test", false, GetParam());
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
  EXPECT_EQ(rec::encoding_of(*db), GetParam());
  EXPECT_EQ(count(*db, Stream::kImu), 40);
  EXPECT_EQ(count(*db, Stream::kGroundTruth), 40);
  EXPECT_EQ(count(*db, Stream::kState), 20);
  EXPECT_EQ(count(*db, Stream::kMotorCommand), 20);
  EXPECT_EQ(rec::flights_with(*db, Stream::kImu), (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(db->execAndGet("SELECT sum(imu) FROM commits").getInt64(), 40);
  EXPECT_EQ(db->execAndGet("SELECT label FROM flights WHERE flight=1").getString(), "rotor 3 loss signal");
  EXPECT_EQ(db->execAndGet("SELECT payload FROM flights WHERE flight=1").getDouble(), 0.25);
  EXPECT_EQ(db->execAndGet("SELECT outcome FROM flights WHERE flight=2").getString(), "crashed");
  EXPECT_EQ(db->execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
  rec::expand_streams(*db);  // SQL of one's own, on either encoding
  EXPECT_EQ(db->execAndGet("SELECT count(*) FROM ground_truth WHERE condition='failure' AND rotor=2").getInt64(), 20);
  EXPECT_NEAR(db->execAndGet("SELECT gyro_z FROM imu WHERE flight=2 AND seq=19").getDouble(), 9.3, gyro_tolerance());
  EXPECT_EQ(db->execAndGet("PRAGMA integrity_check").getString(), "ok");
  // The same through the readers: every sample in order, with its truth.
  std::vector<std::uint32_t> seen;
  rec::scan_imu(*db, [&](std::uint32_t flight, const std::vector<rec::ImuRow>& imu,
                         const std::vector<const rec::TruthRow*>& truth) {
    seen.push_back(flight);
    ASSERT_EQ(imu.size(), 20u);
    ASSERT_EQ(truth.size(), 20u);
    for (std::size_t i = 0; i < imu.size(); ++i) {
      EXPECT_EQ(imu[i].seq, i);
      EXPECT_EQ(imu[i].stamp_ns, (i / 2) * 4000000 - 2000000 * (1 - i % 2));
      EXPECT_NEAR(imu[i].v[0], 0.1 * flight, gyro_tolerance());
      EXPECT_NEAR(imu[i].v[2], 0.3 + double(i / 2), gyro_tolerance());
      EXPECT_NEAR(imu[i].v[5], -9.81, GetParam() == Encoding::kRows ? 0.0 : std::ldexp(1.0, -15));
      ASSERT_TRUE(truth[i]);
      EXPECT_EQ(truth[i]->condition, i / 2 >= 5 ? 5 : 0);
      EXPECT_EQ(truth[i]->rotor, i / 2 >= 5 ? 2 : 0);
      EXPECT_EQ(truth[i]->severity, i / 2 >= 5 ? 1.0 : 0.0);
      EXPECT_EQ(truth[i]->conditions, (std::array<int, 4>{0, i / 2 >= 5 ? 5 : 0, 0, i / 2 >= 7 ? 2 : 0}));
      EXPECT_NEAR(truth[i]->effectiveness[3], i / 2 >= 7 ? 0.6 : 1.0, std::ldexp(1.0, -21));
      EXPECT_EQ(truth[i]->effectiveness[1], i / 2 >= 5 ? 0.0 : 1.0);
    }
  });
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{1, 2}));
  const std::vector<rec::StateRow> states = rec::read_states(*db, 2);
  ASSERT_EQ(states.size(), 10u);
  EXPECT_EQ(states[3].stamp_ns, 12000000u);
  EXPECT_EQ(states[3].v[0], 2.0);   // position n: a multiple of its resolution, exact
  EXPECT_EQ(states[3].v[6], 1.0);   // qw
  EXPECT_NEAR(states[3].v[17], 12.1, GetParam() == Encoding::kRows ? 0.0 : std::ldexp(1.0, -15));
  EXPECT_EQ(rec::phase_name(states[3].phase), std::string("airborne"));
  const std::vector<rec::CommandRow> commands = rec::read_commands(*db, 1);
  ASSERT_EQ(commands.size(), 10u);
  EXPECT_EQ(commands[9].u[3], 0.5);
  db.reset();
  remove_db(path);
}

TEST_P(Recording, RefusesToOverwrite) {
  const std::string path = this->path("exists");
  { RecordingWriter w(path, "test", false, GetParam()); }
  try {
    RecordingWriter again(path);
    FAIL() << "an existing recording was opened for writing";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exists"), std::string::npos) << e.what();
  }
  remove_db(path);
}

TEST_P(Recording, UncommittedRowsAreNotInTheFileCommittedOnesAre) {
  const std::string path = this->path("partial");
  auto w = std::make_unique<RecordingWriter>(path, "test", false, GetParam());
  w->set_chunk_hold(0);  // a commit writes every sample it has
  w->add(batch(0, 1));
  w->commit();
  w->add(batch(1, 1));  // never committed
  // Read while the writer is still open (another process would see the same).
  {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    EXPECT_EQ(count(db, Stream::kImu), 2);
    EXPECT_EQ(count(db, Stream::kState), 1);
    EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "0");
  }
  w.reset();  // closes: commits the rest
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  EXPECT_EQ(count(db, Stream::kImu), 4);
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

TEST_P(Recording, AbandonKeepsExactlyTheCommittedTransactions) {
  const std::string path = this->path("abandon");
  {
    RecordingWriter w(path, "test", false, GetParam());
    w.set_chunk_hold(0);
    w.add(batch(0, 2));
    w.commit();
    w.add(batch(1, 2));  // e.g. the batch during which the disk filled up
    w.abandon();
  }  // the destructor must not commit it either
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  EXPECT_EQ(count(db, Stream::kImu), 4);
  EXPECT_EQ(db.execAndGet("SELECT sum(imu) FROM commits").getInt64(), 4);
  EXPECT_EQ(db.execAndGet("PRAGMA integrity_check").getString(), "ok");
  remove_db(path);
}

// The final batch restates each flight's last state with its end phase; the
// state is marked, not written twice, wherever it is by then (still pending,
// or in a chunk a commit wrote).
TEST_P(Recording, TheFinalBatchMarksTheLastStateOnce) {
  for (const bool committed_first : {false, true}) {
    const std::string path = this->path(committed_first ? "final_committed" : "final_pending");
    {
      RecordingWriter w(path, "test", false, GetParam());
      for (std::uint64_t s = 0; s < 4; ++s) w.add(batch(s, 2));
      if (committed_first) w.commit();
      rg::RecordBatch last;
      last.last(true);
      last.stamp_ns(3 * 4000000);
      for (std::uint32_t v = 1; v <= 2; ++v) {
        rg::VehicleState st = batch(3, 2).states()[v - 1];
        st.phase(rg::PHASE_FINISHED);
        last.states().push_back(st);
      }
      w.add(last);
      w.close();
    }
    auto db = rec::open_recording(path);
    for (std::uint32_t v = 1; v <= 2; ++v) {
      const auto states = rec::read_states(*db, v);
      ASSERT_EQ(states.size(), 4u) << committed_first;
      EXPECT_EQ(rec::phase_name(states.back().phase), std::string("finished")) << committed_first;
      EXPECT_EQ(rec::phase_name(states[2].phase), std::string("airborne"));
    }
    db.reset();
    remove_db(path);
  }
}

// A recorder restarted with --resume appends in the file's own encoding,
// whatever it was asked for, and marks the hole.
TEST_P(Recording, ResumeAppendsInTheFilesEncodingAndMarksTheGap) {
  const std::string path = this->path("resume");
  {
    RecordingWriter w(path, "test", false, GetParam());
    w.set_chunk_hold(0);
    for (std::uint64_t s = 0; s < 3; ++s) w.add(batch(s, 1));
    w.commit();
    w.abandon();  // killed
  }
  const Encoding other = GetParam() == Encoding::kRows ? Encoding::kCompact : Encoding::kRows;
  {
    RecordingWriter w(path, "test", true, other);
    EXPECT_TRUE(w.resumed());
    EXPECT_EQ(w.encoding(), GetParam());
    for (std::uint64_t s = 5; s < 8; ++s) w.add(batch(s, 1));
    w.close();
    EXPECT_EQ(w.gaps(), 1u);
  }
  auto db = rec::open_recording(path);
  EXPECT_EQ(rec::encoding_of(*db), GetParam());
  EXPECT_EQ(count(*db, Stream::kImu), 12);
  EXPECT_EQ(db->execAndGet("SELECT from_seq || '-' || to_seq || ' ' || reason FROM gaps").getString(),
            "6-9 recorder restart");
  const auto imu = rec::read_imu(*db, 1);
  ASSERT_EQ(imu.size(), 12u);
  EXPECT_EQ(imu[5].seq, 5u);
  EXPECT_EQ(imu[6].seq, 10u);
  db.reset();
  remove_db(path);
}

// A large flight goes into several chunks (kChunkSamples each at most) and
// reads back whole and in order.
TEST(RecordingCompact, ALongFlightSpansChunksAndReadsBackInOrder) {
  const std::string path = temp_path("long");
  const std::uint64_t steps = RecordingWriter::kChunkSamples + 100;  // two IMU samples a step
  {
    RecordingWriter w(path, "test", false, Encoding::kCompact);
    for (std::uint64_t s = 0; s < steps; ++s) w.add(batch(s, 1));
    w.close();
  }
  auto db = rec::open_recording(path);
  EXPECT_EQ(db->execAndGet("SELECT count(*) FROM chunks WHERE stream='imu'").getInt64(), 3);
  EXPECT_EQ(db->execAndGet("SELECT sum(samples) FROM chunks WHERE stream='imu'").getInt64(), std::int64_t(2 * steps));
  const auto imu = rec::read_imu(*db, 1);
  ASSERT_EQ(imu.size(), 2 * steps);
  for (std::size_t i = 0; i < imu.size(); ++i) ASSERT_EQ(imu[i].seq, i);
  db.reset();
  remove_db(path);
}

// The shards of one campaign are in one encoding: a merge of both is refused
// (naming the files) and leaves nothing.
TEST(RecordingMerge, RefusesRecordingsOfTwoEncodings) {
  const std::string a = temp_path("merge_rows"), b = temp_path("merge_compact"), out = temp_path("merge_out");
  {
    RecordingWriter w(a, "test", false, Encoding::kRows);
    w.add(batch(0, 1));
  }
  {
    RecordingWriter w(b, "test", false, Encoding::kCompact);
    rg::RecordBatch x = batch(0, 2);
    x.imu().erase(x.imu().begin(), x.imu().begin() + 2);  // vehicle 2 only
    x.truth().clear();
    x.states().clear();
    x.commands().clear();
    w.add(x);
  }
  try {
    rec::merge_recordings(out, {a, b});
    FAIL() << "merged two encodings";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("encoding"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(b), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  remove_db(a);
  remove_db(b);
}

// A recording written again in the other encoding: every table's rows, the
// streams within the compact resolution; compact -> rows -> compact gives
// the very same samples (a value on the grid stays on it).
TEST(RecordingConvert, RowsToCompactAndBackKeepsEverything) {
  const std::string rows = temp_path("convert_rows"), compact = temp_path("convert_compact"),
                    back = temp_path("convert_back"), again = temp_path("convert_again");
  {
    RecordingWriter w(rows, "test", false, Encoding::kRows);
    rg::FlightInfo f;
    f.vehicle_id(1);
    f.model("iris");
    w.add(f);
    for (std::uint64_t s = 0; s < 30; ++s) w.add(batch(s, 2));
    rg::VehicleEvent e;
    e.vehicle_id(2);
    e.kind(rg::EVENT_CRASHED);
    e.stamp_ns(40000000);
    w.add(e);
    w.close();
  }
  const rec::ConvertStats st = rec::convert_recording(rows, compact, Encoding::kCompact);
  EXPECT_EQ(st.from, Encoding::kRows);
  EXPECT_EQ(st.imu, 120u);
  EXPECT_THROW(rec::convert_recording(rows, compact, Encoding::kCompact), std::runtime_error) << "never overwritten";
  rec::convert_recording(compact, back, Encoding::kRows);
  rec::convert_recording(back, again, Encoding::kCompact);
  auto a = rec::open_recording(rows), b = rec::open_recording(compact), c = rec::open_recording(back),
       d = rec::open_recording(again);
  EXPECT_EQ(rec::encoding_of(*b), Encoding::kCompact);
  EXPECT_EQ(rec::encoding_of(*c), Encoding::kRows);
  for (auto* db : {b.get(), c.get(), d.get()}) {
    EXPECT_EQ(db->execAndGet("SELECT outcome FROM flights WHERE flight=2").getString(), "crashed");
    EXPECT_EQ(db->execAndGet("SELECT count(*) FROM events").getInt(), 1);
    EXPECT_EQ(db->execAndGet("SELECT sum(imu) FROM commits").getInt64(), 120);
    EXPECT_EQ(db->execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
    EXPECT_EQ(count(*db, Stream::kImu), 120);
    EXPECT_EQ(count(*db, Stream::kGroundTruth), 120);
    EXPECT_EQ(count(*db, Stream::kState), 60);
    EXPECT_EQ(count(*db, Stream::kMotorCommand), 60);
  }
  for (std::uint32_t flight : {1u, 2u}) {
    const auto x = rec::read_imu(*a, flight), y = rec::read_imu(*b, flight), z = rec::read_imu(*c, flight),
               w = rec::read_imu(*d, flight);
    ASSERT_EQ(x.size(), 60u);
    ASSERT_EQ(y.size(), x.size());
    ASSERT_EQ(w.size(), x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(y[i].seq, x[i].seq);
      EXPECT_EQ(y[i].stamp_ns, x[i].stamp_ns);
      for (std::size_t k = 0; k < 6; ++k) {
        EXPECT_NEAR(y[i].v[k], x[i].v[k], std::ldexp(1.0, k < 3 ? -18 : -15));
        EXPECT_EQ(z[i].v[k], y[i].v[k]);
        EXPECT_EQ(w[i].v[k], y[i].v[k]);
      }
    }
    const auto sx = rec::read_states(*a, flight), sy = rec::read_states(*d, flight);
    ASSERT_EQ(sy.size(), sx.size());
    EXPECT_EQ(sy.back().phase, sx.back().phase);
    EXPECT_NEAR(sy.back().v[17], sx.back().v[17], std::ldexp(1.0, -15));
  }
  a.reset(), b.reset(), c.reset(), d.reset();
  for (const auto& p : {rows, compact, back, again}) remove_db(p);
}

// The compact writer holds a flight's samples back for a chunk: a commit
// writes none of a short run unless it waited the hold or its flight ended,
// and counts in its commits row only what it wrote; close() writes the rest.
TEST(RecordingCompact, ACommitWritesFullOldOrEndedChunksAndCountsWhatItWrote) {
  const std::string path = temp_path("hold");
  {
    RecordingWriter w(path, "test", false, Encoding::kCompact);
    w.set_chunk_hold(3600);
    for (std::uint64_t s = 0; s < 10; ++s) w.add(batch(s, 2));
    w.commit();
    {
      SQLite::Database db(path, SQLite::OPEN_READONLY);
      EXPECT_EQ(count(db, Stream::kImu), 0) << "a short run waits for its chunk";
      EXPECT_EQ(db.execAndGet("SELECT coalesce(sum(imu), 0) FROM commits").getInt64(), 0);
    }
    rg::VehicleEvent e;
    e.vehicle_id(2);
    e.kind(rg::EVENT_FINISHED);
    e.stamp_ns(40000000);
    w.add(e);
    w.commit();
    {
      SQLite::Database db(path, SQLite::OPEN_READONLY);
      EXPECT_EQ(count(db, Stream::kImu, 2), 20) << "an ended flight's samples are written at the next commit";
      EXPECT_EQ(count(db, Stream::kImu, 1), 0);
      EXPECT_EQ(db.execAndGet("SELECT sum(imu) FROM commits").getInt64(), 20);
    }
    // A full chunk is written at the commit whatever the hold, and the
    // flight's other streams with it (one span of each).
    for (std::uint64_t s = 10; s < 10 + RecordingWriter::kMinChunk / 2; ++s) w.add(batch(s, 1));
    w.commit();
    {
      SQLite::Database db(path, SQLite::OPEN_READONLY);
      EXPECT_EQ(count(db, Stream::kImu, 1), std::int64_t(RecordingWriter::kMinChunk) + 20);
      EXPECT_EQ(count(db, Stream::kState, 1), std::int64_t(RecordingWriter::kMinChunk / 2) + 10)
          << "its states (one a step) are short of a chunk, written with the IMU's";
      EXPECT_EQ(count(db, Stream::kMotorCommand, 1), std::int64_t(RecordingWriter::kMinChunk / 2) + 10);
    }
    w.add(batch(600, 1));
    w.close();
  }
  auto db = rec::open_recording(path);
  EXPECT_EQ(count(*db, Stream::kImu, 1), std::int64_t(RecordingWriter::kMinChunk) + 22);
  EXPECT_EQ(count(*db, Stream::kState, 1), std::int64_t(RecordingWriter::kMinChunk / 2) + 11);
  EXPECT_EQ(db->execAndGet("SELECT sum(imu) FROM commits").getInt64(), count(*db, Stream::kImu));
  EXPECT_EQ(db->execAndGet("SELECT sum(state) FROM commits").getInt64(), count(*db, Stream::kState));
  db.reset();
  remove_db(path);
}

// A condition code outside the six (a file from elsewhere, a newer build):
// read back as such, NULL in SQL and in a rows copy, never a name made up.
TEST(RecordingCompact, AnUnknownConditionCodeStaysUnknown) {
  const std::string path = temp_path("unknown_condition"), rows = temp_path("unknown_condition_rows");
  {
    RecordingWriter w(path, "test", false, Encoding::kCompact);
    rg::RecordBatch b = batch(0, 1);
    b.truth()[1].condition(static_cast<rg::FaultCondition>(9));
    w.add(b);
    w.close();
  }
  {
    auto db = rec::open_recording(path);
    std::vector<int> codes;
    rec::scan_truth(*db, [&](std::uint32_t, const std::vector<rec::TruthRow>& t) {
      for (const auto& r : t) codes.push_back(r.condition);
    });
    EXPECT_EQ(codes, (std::vector<int>{0, 9}));
    rec::expand_streams(*db);
    EXPECT_EQ(db->execAndGet("SELECT count(*) FROM ground_truth WHERE condition IS NULL").getInt(), 1);
  }
  rec::convert_recording(path, rows, Encoding::kRows);
  {
    auto db = rec::open_recording(rows);
    EXPECT_EQ(db->execAndGet("SELECT count(*) FROM ground_truth WHERE condition IS NULL").getInt(), 1);
    EXPECT_EQ(db->execAndGet("SELECT condition FROM ground_truth WHERE seq = 0").getString(), "hover");
  }
  remove_db(path);
  remove_db(rows);
}

// A rows recording from before the per-rotor truth (its ground_truth table
// without those columns): read with each rotor's state from the label, and
// resumed with the columns added, the new rows carrying them.
TEST(RecordingRows, ARecordingWithoutPerRotorTruthReadsItFromTheLabelAndResumes) {
  const std::string path = temp_path("old_rows");
  {
    RecordingWriter w(path, "test", false, Encoding::kRows);
    w.set_chunk_hold(0);
    for (std::uint64_t s = 0; s < 8; ++s) w.add(batch(s, 1));
    w.close();
  }
  {
    // As an older build wrote it: the table without the per-rotor columns.
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    db.exec("CREATE TABLE old AS SELECT flight, seq, stamp_ns, condition, rotor, severity FROM ground_truth;"
            "DROP TABLE ground_truth; ALTER TABLE old RENAME TO ground_truth;");
  }
  {
    auto db = rec::open_recording(path);
    std::vector<rec::TruthRow> rows;
    rec::scan_truth(*db, [&](std::uint32_t, const std::vector<rec::TruthRow>& t) { rows = t; });
    ASSERT_EQ(rows.size(), 16u);
    EXPECT_EQ(rows[15].conditions, (std::array<int, 4>{0, 5, 0, 0})) << "the label's rotor alone";
    EXPECT_EQ(rows[15].effectiveness, (std::array<double, 4>{1, 0, 1, 1}));
    EXPECT_EQ(rows[0].conditions, (std::array<int, 4>{0, 0, 0, 0}));
  }
  {
    RecordingWriter w(path, "test", true);
    w.add(batch(8, 1));
    w.close();
  }
  auto db = rec::open_recording(path);
  std::vector<rec::TruthRow> rows;
  rec::scan_truth(*db, [&](std::uint32_t, const std::vector<rec::TruthRow>& t) { rows = t; });
  ASSERT_EQ(rows.size(), 18u);
  EXPECT_EQ(rows[17].conditions, (std::array<int, 4>{0, 5, 0, 2})) << "a new row's own per-rotor truth";
  EXPECT_EQ(rows[17].effectiveness[3], 0.6);
  EXPECT_EQ(rows[15].conditions, (std::array<int, 4>{0, 5, 0, 0})) << "an old row's still from its label";
  db.reset();
  remove_db(path);
}

// A compact recording from before the per-rotor truth (its ground-truth
// chunks of seq, stamp; severity; condition, rotor): read with each rotor's
// state from the label, as the rows encoding's old files are.
TEST(RecordingCompact, GroundTruthChunksFromBeforeThePerRotorTruthReadFromTheLabel) {
  const std::string path = temp_path("old_compact");
  {
    RecordingWriter w(path, "test", false, Encoding::kCompact);
    for (std::uint64_t s = 0; s < 8; ++s) w.add(batch(s, 1));
    w.close();
  }
  {
    // As an older build wrote them: each ground-truth chunk without the per-rotor columns.
    SQLite::Database db(path, SQLite::OPEN_READWRITE);
    const auto& sh = rec::detail::shape(rec::Stream::kGroundTruth);
    SQLite::Statement q(db, "SELECT rowid, data FROM chunks WHERE stream = 'ground_truth'");
    std::vector<std::pair<std::int64_t, std::string>> old;
    while (q.executeStep()) {
      const SQLite::Column blob = q.getColumn(1);
      rec::chunk::Columns c;
      rec::chunk::decode(blob.getBlob(), std::size_t(blob.getBytes()), sh.ints, sh.reals, sh.codes, c);
      c.reals.resize(1);
      c.codes.resize(2);
      old.emplace_back(q.getColumn(0).getInt64(), rec::chunk::encode(c, {-20}));
    }
    ASSERT_FALSE(old.empty());
    for (const auto& [rowid, data] : old) {
      SQLite::Statement put(db, "UPDATE chunks SET data = ?2 WHERE rowid = ?1");
      put.bind(1, rowid);
      put.bind(2, data.data(), static_cast<int>(data.size()));
      put.exec();
    }
  }
  auto db = rec::open_recording(path);
  std::vector<rec::TruthRow> rows;
  rec::scan_truth(*db, [&](std::uint32_t, const std::vector<rec::TruthRow>& t) { rows = t; });
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_EQ(rows[15].condition, 5);
  EXPECT_EQ(rows[15].conditions, (std::array<int, 4>{0, 5, 0, 0})) << "the label's rotor alone";
  EXPECT_EQ(rows[15].effectiveness, (std::array<double, 4>{1, 0, 1, 1}));
  EXPECT_EQ(rows[0].conditions, (std::array<int, 4>{0, 0, 0, 0}));
  db.reset();
  remove_db(path);
}
