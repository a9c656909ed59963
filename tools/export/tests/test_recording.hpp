// A small hand-made recording whose export is known by hand, and a strict
// RFC 4180 reader for the CSV exports.
//
// Flight 1 (FlightInfo: payload 0.5 kg, wind 2 m/s from 0.25 rad, turbulence 1.5):
//   steps k = 0..10 at 250 Hz: state k at 4k ms (k = 0: the state at t = 0, no IMU);
//   IMU seq 2k-2 at 4k-2 ms and seq 2k-1 at 4k ms (500 Hz), so seq s sees state
//   (s+1)/2; motor command of step k stamped 4(k-1) ms, u = (0.1 k, 0.2, 0.3, 0.4).
//   Attitude A (yaw 30 deg, pitch 10 deg) with velocity NED (3, 0, -1) for k < 5,
//   attitude B (roll 20 deg) with velocity (0, 1, 0) from k = 5 (seq 9 on).
//   Position (0.1 k, -0.2 k, -10 - k). Label hover, then rotor 2 failure from seq 7.
//   Wind change at 12 ms (= seq 5's stamp, a step boundary) to 5 m/s from 3.0 rad, no
//   turbulence: it acts on the step after, from seq 6.
//   Gain switch at 16 ms (= seq 7's stamp) to "paper table2", acting from seq 8.
//   Finished at 40 ms.
// Flight 2 (no FlightInfo: payload and wind missing): steps 1..3, labels rotor 3
//   loss signal; states only from 8 ms (seq 3 on), commands only from 8 ms; level,
//   at rest at (5, 5, -2). Gain set name with a quote, a comma, a double quote
//   and a per cent sign from t = 0. Crashed.
// Flight 3: a FlightInfo and no IMU rows.
// Rows are interleaved by step across flights, as a recorder writes them.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "recording/recording.hpp"

namespace rotorguard::exporter::testing {

inline constexpr double kPi = 3.14159265358979323846;
inline double deg(double d) { return d * kPi / 180.0; }
inline constexpr const char* kOddGains = "it's, \"odd\" 100%";

// Quaternion (w, x, y, z) of ZYX Euler angles: qz(psi) * qy(theta) * qx(phi).
inline std::array<double, 4> quaternion(double phi, double theta, double psi) {
  const double cr = std::cos(phi / 2), sr = std::sin(phi / 2), cp = std::cos(theta / 2), sp = std::sin(theta / 2),
               cy = std::cos(psi / 2), sy = std::sin(psi / 2);
  return {cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr, cy * sp * cr + sy * cp * sr,
          sy * cp * cr - cy * sp * sr};
}

inline void add_step(rotorguard::RecordBatch& b, std::uint32_t flight, int k, bool state, bool command) {
  const std::uint64_t ms = 1000000;
  if (k > 0) {
    for (int j = 0; j < 2; ++j) {
      const std::uint64_t seq = 2 * k - 2 + j;
      rotorguard::ImuSample s;
      s.vehicle_id(flight);
      s.seq(seq);
      s.stamp_ns((4 * k - 2 + 2 * j) * ms);
      s.gyro({0.001 * seq, -0.002 * seq, 0.5});
      s.specific_force({0.1, -0.2, -9.81});
      b.imu().push_back(s);
      rotorguard::GroundTruth t;
      t.vehicle_id(flight);
      t.seq(seq);
      t.stamp_ns(s.stamp_ns());
      if (flight == 2) {
        t.condition(rotorguard::CONDITION_LOSS_SIGNAL);
        t.rotor(3);
        t.severity(0.3);
      } else if (seq >= 7) {
        t.condition(rotorguard::CONDITION_FAILURE);
        t.rotor(2);
        t.severity(1.0);
      }
      b.truth().push_back(t);
    }
  }
  if (state) {
    rotorguard::VehicleState st;
    st.vehicle_id(flight);
    st.stamp_ns(4 * k * ms);
    if (flight == 2) {
      st.position({5, 5, -2});
      st.attitude({1, 0, 0, 0});
    } else {
      st.position({0.1 * k, -0.2 * k, -10.0 - k});
      st.velocity(k < 5 ? std::array<double, 3>{3, 0, -1} : std::array<double, 3>{0, 1, 0});
      st.attitude(k < 5 ? quaternion(0, deg(10), deg(30)) : quaternion(deg(20), 0, 0));
    }
    st.angular_velocity({0.01 * k, 0.02 * k, 0.03 * k});
    st.rotor_speed({400.0 + k, 401.0 + k, 402.0 + k, 403.0 + k});
    st.phase(rotorguard::PHASE_AIRBORNE);
    st.battery_voltage(12.6 - 0.01 * k);
    st.battery_current(10.0 + k);
    st.wind_velocity({1.0 * k, 2.0 * k, 3.0 * k});
    b.states().push_back(st);
  }
  if (command && k > 0) {
    rotorguard::MotorCommand c;
    c.vehicle_id(flight);
    c.stamp_ns(4 * (k - 1) * ms);
    c.command({0.1 * k, 0.2, 0.3, 0.4});
    b.commands().push_back(c);
  }
}

// The rows encoding by default: the tests' hand-computed values are exact there.
inline std::string make_recording(const std::string& path,
                                  recording::Encoding encoding = recording::Encoding::kRows) {
  recording::RecordingWriter w(path, "export_test", false, encoding);
  rotorguard::FlightInfo f;
  f.vehicle_id(1);
  f.model("iris");
  f.payload(0.5);
  f.wind_speed(2.0);
  f.wind_direction(0.25);
  f.turbulence_w20(1.5);
  f.control_rate(250);
  f.imu_rate(500);
  w.add(f);
  f.vehicle_id(3);
  w.add(f);
  rotorguard::FaultCommand fc;
  fc.vehicle_id(1);
  fc.condition(rotorguard::CONDITION_FAILURE);
  fc.rotor(2);
  fc.onset_ns(14000000);
  w.add(fc);
  fc.vehicle_id(2);
  fc.condition(rotorguard::CONDITION_LOSS_SIGNAL);
  fc.rotor(3);
  fc.onset_ns(0);
  w.add(fc);
  rotorguard::WindCommand wind;
  wind.vehicle_id(1);
  wind.at_ns(12000000);
  wind.speed(5.0);
  wind.direction(3.0);
  w.add(wind);
  rotorguard::GainCommand g;
  g.vehicle_id(1);
  g.at_ns(16000000);
  g.name("paper table2");
  w.add(g);
  g.vehicle_id(2);
  g.at_ns(0);
  g.name(kOddGains);
  w.add(g);
  for (int k = 0; k <= 10; ++k) {
    rotorguard::RecordBatch b;
    b.stamp_ns(4000000ull * k);
    if (k >= 1 && k <= 3) add_step(b, 2, k, k >= 2, k >= 3);
    add_step(b, 1, k, true, true);
    w.add(b);
    if (k % 4 == 3) w.commit();
  }
  for (auto [flight, kind, stamp_ns] : {std::tuple{1u, rotorguard::EVENT_FINISHED, 40000000ull},
                                        std::tuple{2u, rotorguard::EVENT_CRASHED, 12000000ull}}) {
    rotorguard::VehicleEvent e;
    e.vehicle_id(flight);
    e.kind(kind);
    e.stamp_ns(stamp_ns);
    w.add(e);
  }
  w.close();
  return path;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

// RFC 4180, strictly: CRLF after every record, quotes only around a whole field,
// "" inside quotes, every record as wide as the header.
inline Table read_csv(const std::string& path) {
  const std::string s = slurp(path);
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> rec;
  std::string field;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] == '"') {
      ++i;
      for (;; ++i) {
        if (i >= s.size()) throw std::runtime_error("unterminated quote");
        if (s[i] == '"') {
          if (i + 1 < s.size() && s[i + 1] == '"') {
            field.push_back('"');
            ++i;
          } else {
            ++i;
            break;
          }
        } else {
          field.push_back(s[i]);
        }
      }
    } else {
      while (i < s.size() && s[i] != ',' && s[i] != '\r' && s[i] != '\n') {
        if (s[i] == '"') throw std::runtime_error("quote inside an unquoted field");
        field.push_back(s[i++]);
      }
    }
    if (i < s.size() && s[i] == ',') {
      rec.push_back(std::move(field));
      field.clear();
      ++i;
    } else if (i + 1 < s.size() && s[i] == '\r' && s[i + 1] == '\n') {
      rec.push_back(std::move(field));
      field.clear();
      records.push_back(std::move(rec));
      rec.clear();
      i += 2;
    } else {
      throw std::runtime_error("record not ended by CRLF at byte " + std::to_string(i));
    }
  }
  if (records.empty()) throw std::runtime_error("no header");
  Table t;
  t.header = records.front();
  t.rows.assign(records.begin() + 1, records.end());
  for (const auto& r : t.rows) {
    if (r.size() != t.header.size()) throw std::runtime_error("a record is not as wide as the header");
  }
  return t;
}

// Parses all of s as a double (nothing left over).
inline double to_double(const std::string& s) {
  std::size_t used = 0;
  const double v = std::stod(s, &used);
  if (used != s.size()) throw std::runtime_error("not a number: '" + s + "'");
  return v;
}

}  // namespace rotorguard::exporter::testing
