// rotorguard-export --format ulog: a recording's flights as PX4 ULog files,
// one per flight, that PX4's own tools (Flight Review, PlotJuggler, pyulog)
// open, and rotorguard-import reads back.
//
// Topics (message definitions as PX4 flattens them; timestamps us since the
// flight's clock started, i.e. its stamp_ns / 1000):
//  - sensor_combined: the IMU, gyro_rad and accelerometer_m_s2 (body FRD, SI,
//    float32 as PX4 logs them), gyro_integral_dt / accelerometer_integral_dt
//    the step to the previous sample [us];
//  - actuator_motors: the motor commands, control[0..3] in 0-1 (rotorguard's
//    rotor order, PX4's for a quad-X), control[4..11] NaN (unused);
//  - rotorguard_truth: per IMU sample its ground truth (seq, condition 0 hover
//    .. 5 failure, rotor 0-4, severity 0-1, and every rotor's own condition
//    and remaining effectiveness: rotor_conditions[4], rotor_effectiveness[4]);
//  - rotorguard_detection: rotorguard-inference's detections recorded with the
//    flight (seq, label's condition and rotor, debounced state 0 warming up,
//    1 nominal, 2 alarm, 3 grounded, the alarm's condition and rotor, margin, latency,
//    the probabilities in the model's class order, `classes` of them used);
//  - vehicle_land_detected: the flight phase at each change of the
//    recording's spawned/took_off/landed/crashed events (landed,
//    maybe_landed and ground_contact together), as PX4's land detector.
// Info: sys_name "rotorguard", the recording, the flight and its label;
// parameter IMU_INTEG_RATE (the flight's IMU rate, rounded). The file is
// written as OUT.tmp and renamed when complete.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rotorguard::exporter {

struct UlogExportStats {
  std::vector<std::string> files;  // one per flight, in flight order
  std::uint64_t imu = 0, commands = 0, detections = 0, phases = 0, bytes = 0;
  double seconds = 0;
};

// Writes every flight (or those of `flights`) of recording `in`: with one
// flight, to the file `out`; with several, into the directory `out`
// (created) as flight-<id>.ulg. Throws std::runtime_error naming the file:
// not a recording, no IMU rows, a flight without IMU rows, unwritable output.
UlogExportStats export_ulog(const std::string& in, const std::string& out, const std::vector<std::uint32_t>& flights);

}  // namespace rotorguard::exporter
