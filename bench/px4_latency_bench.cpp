// rotorguard-bench-px4-latency: PX4 sample to detection read, against a plain
// DDS delivery of the same sample, in one run.
//
// It starts rotorguard-inference --source px4 and writes PX4's
// sensor_combined (rt/uav_<i>/fmu/out/sensor_combined, best effort, as the
// uXRCE-DDS agent does) for --vehicles vehicles at --rate in real time, with
// PX4's microsecond stamps. Two readers in this process measure, from the
// write of each sample (steady clock):
//   detection: a reader of rotorguard/detection, the detection whose
//              stamp_ns is that sample's (PX4 sample -> DDS -> ring -> CNN ->
//              DDS -> here: two hops and the inference);
//   echo:      a second reader of the PX4 topic itself (one hop: the plain
//              DDS delivery of the same sample to another process' reader
//              would be no faster; intra-process delivery is off, so that it
//              crosses the transport as the inference's does).
// Both print p50/p99/max [us] and how many samples were matched.
//
// The model: --model, else config/models/px4-250.rgm if it ships, else the
// shipped 500 Hz default.rgm relabelled as a model of --rate (the same
// network and cost per sample; for timing only, its labels mean nothing at
// another rate).
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "dds/foreign_types.hpp"
#include "model/model_file.hpp"
#include "process/process.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace {

namespace rg = rotorguard;
using Clock = std::chrono::steady_clock;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
  std::size_t n = 0;
};
Percentiles percentiles(std::vector<double> us) {
  Percentiles p;
  p.n = us.size();
  if (us.empty()) return p;
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) { return us[std::min(us.size() - 1, std::size_t(q * double(us.size())))]; };
  p.p50 = at(0.5), p.p99 = at(0.99), p.max = us.back();
  return p;
}

constexpr std::uint64_t kBootUs = 42'000'000;  // PX4 up for 42 s when the bench starts

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-bench-px4-latency: PX4 sensor_combined at --rate for --vehicles vehicles in real time "
               "into rotorguard-inference --source px4; prints PX4 sample -> detection read latency and the plain DDS "
               "delivery of the same sample to a second reader, p50/p99/max"};
  int vehicles = 4, domain = 105;
  double rate = 250, seconds = 20;
  std::string model;
  app.add_option("--vehicles", vehicles, "PX4 vehicles (namespaces uav_1..)")->check(CLI::Range(1, 256))->capture_default_str();
  app.add_option("--rate", rate, "sensor_combined rate per vehicle [Hz]")->check(CLI::Range(10.0, 2000.0))->capture_default_str();
  app.add_option("--seconds", seconds, "How long to write, after a 2 s warm-up of the windows")
      ->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  app.add_option("--domain", domain, "DDS domain")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--model", model, "Model for the inference (default: px4-250.rgm, else default.rgm relabelled)");
  rotorguard::config::add_print_schema(app, "rotorguard-bench-px4-latency", {});
  return rg::util::run_main(app, argc, argv, [&] {
    namespace fs = std::filesystem;
    const std::string tmp = (fs::temp_directory_path() / ("rotorguard-px4-bench-" + std::to_string(::getpid()))).string();
    fs::create_directories(tmp);
    if (model.empty()) {
      const std::string px4 = rg::util::resolve_shipped("config/models/px4-250.rgm");
      if (fs::exists(px4) && std::abs(rate - 250) < 1e-9) {
        model = px4;
      } else {
        rg::model::ModelFile m = rg::model::load(rg::util::resolve_shipped("config/models/default.rgm"));
        std::printf("model: config/models/default.rgm relabelled as %.6g Hz (timing only)\n", rate);
        m.imu_rate_hz = rate;
        model = tmp + "/timing.rgm";
        rg::model::save(model, m);
      }
    }
    const std::string profiles = tmp + "/writer.xml";
    std::ofstream(profiles) << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="uxrce_agent_writer">
      <qos><reliability><kind>BEST_EFFORT</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>5</depth></historyQos></topic>
    </data_writer>
  </profiles>
</dds>
)";
    // The echo reader must cross the transport, as the inference's samples do.
    eprosima::fastrtps::LibrarySettingsAttributes library;
    library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);

    const std::string exe = rg::util::executable_dir() + "/rotorguard-inference";
    const pid_t inference = rg::process::spawn_logged(
        {exe, "--source", "px4", "--model", model, "--domain", std::to_string(domain), "--forget-after", "60",
         "--max-vehicles", std::to_string(std::max(vehicles, 1))},
        tmp + "/inference.log");

    const auto period = std::chrono::nanoseconds(std::int64_t(1e9 / rate));
    const std::size_t per_vehicle = std::size_t((seconds + 2.0) * rate) + 1;
    const std::size_t warmup = std::size_t(2.0 * rate);
    // Write times per vehicle and sample index; the readers look them up.
    std::vector<std::vector<std::int64_t>> sent(std::size_t(vehicles), std::vector<std::int64_t>(per_vehicle, 0));
    std::mutex mu;
    std::vector<double> detection_us, echo_us;
    detection_us.reserve(std::size_t(vehicles) * per_vehicle);
    echo_us.reserve(std::size_t(vehicles) * per_vehicle);
    const auto index_of = [&](std::uint64_t stamp_us) -> std::int64_t {
      const double k = double(stamp_us - kBootUs) * 1e-6 * rate;
      return std::int64_t(std::llround(k));
    };
    {
      rg::dds::ParticipantOptions po;
      po.domain_id = domain;
      po.name = "rotorguard-bench-px4";
      po.profiles_file = profiles;
      rg::dds::Participant p(po);
      auto detections = p.reader<rotorguard::Detection>(
          rg::dds::stream::kDetection, rg::dds::profile::kStreamReaderBestEffort,
          [&](const rotorguard::Detection& d, const rg::dds::fdds::SampleInfo&) {
            const std::int64_t t = now_ns();
            const std::int64_t k = index_of(d.stamp_ns() / 1000);
            const std::size_t v = d.vehicle_id() - 1;
            if (v >= sent.size() || k < std::int64_t(warmup) || k >= std::int64_t(per_vehicle)) return;
            std::lock_guard<std::mutex> lock(mu);
            if (sent[v][std::size_t(k)] > 0) detection_us.push_back(1e-3 * double(t - sent[v][std::size_t(k)]));
          });
      std::vector<rg::dds::Writer<px4_msgs::msg::dds_::SensorCombined_>> writers;
      std::vector<std::unique_ptr<rg::dds::Reader<px4_msgs::msg::dds_::SensorCombined_>>> echoes;
      for (int v = 1; v <= vehicles; ++v) {
        const std::string topic = "rt/uav_" + std::to_string(v) + "/fmu/out/sensor_combined";
        writers.push_back(p.writer_absolute<px4_msgs::msg::dds_::SensorCombined_>(topic, "uxrce_agent_writer"));
        echoes.push_back(p.reader_absolute<px4_msgs::msg::dds_::SensorCombined_>(
            topic, rg::dds::profile::kStreamReaderBestEffort,
            [&, v](const px4_msgs::msg::dds_::SensorCombined_& s, const rg::dds::fdds::SampleInfo&) {
              const std::int64_t t = now_ns();
              const std::int64_t k = index_of(s.timestamp());
              if (k < std::int64_t(warmup) || k >= std::int64_t(per_vehicle)) return;
              std::lock_guard<std::mutex> lock(mu);
              const std::int64_t w = sent[std::size_t(v - 1)][std::size_t(k)];
              if (w > 0) echo_us.push_back(1e-3 * double(t - w));
            }));
      }
      // Each writer: the inference's reader and the echo.
      if (!rg::dds::wait_until(
              [&] {
                for (auto& w : writers)
                  if (w.matched() < 2) return false;
                return detections->matched() >= 1;
              },
              std::chrono::seconds(30))) {
        throw std::runtime_error("rotorguard-inference did not match within 30 s (log: " + tmp + "/inference.log)");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      const auto t0 = Clock::now();
      for (std::size_t k = 0; k < per_vehicle; ++k) {
        std::this_thread::sleep_until(t0 + period * std::int64_t(k));
        for (int v = 0; v < vehicles; ++v) {
          px4_msgs::msg::dds_::SensorCombined_ s;
          s.timestamp(kBootUs + std::uint64_t(std::llround(double(k) * 1e6 / rate)));
          const float w = 0.02f * float(std::sin(0.01 * double(k) + v));
          s.gyro_rad({w, -w, 0.5f * w});
          s.accelerometer_m_s2({0.1f * w, 0.05f, -9.81f + w});
          s.gyro_integral_dt(std::uint32_t(1e6 / rate));
          s.accelerometer_integral_dt(std::uint32_t(1e6 / rate));
          {
            std::lock_guard<std::mutex> lock(mu);
            sent[std::size_t(v)][k] = now_ns();
          }
          writers[std::size_t(v)].write(s);
        }
      }
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    ::kill(inference, SIGINT);
    int status = 0;
    ::waitpid(inference, &status, 0);
    const Percentiles d = percentiles(detection_us), e = percentiles(echo_us);
    const std::size_t expected = std::size_t(vehicles) * (per_vehicle - warmup);
    std::printf("%d vehicles x %.6g Hz for %.6g s (after 2 s of warm-up), %zu samples\n", vehicles, rate, seconds,
                expected);
    std::printf("PX4 sample -> detection read: p50 %.0f us, p99 %.0f us, max %.0f us (%zu matched)\n", d.p50, d.p99,
                d.max, d.n);
    std::printf("plain DDS delivery (echo reader): p50 %.0f us, p99 %.0f us, max %.0f us (%zu matched)\n", e.p50,
                e.p99, e.max, e.n);
    std::printf("ratio p50 %.2f, p99 %.2f; inference log: %s/inference.log\n", e.p50 > 0 ? d.p50 / e.p50 : 0.0,
                e.p99 > 0 ? d.p99 / e.p99 : 0.0, tmp.c_str());
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
  });
}
