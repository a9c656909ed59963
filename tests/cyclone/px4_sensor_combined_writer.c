/* A PX4 sensor_combined writer on Cyclone DDS (ddsc), for
 * tests/integration/autopilot_input_test.cpp: the same topic and type a PX4
 * uXRCE-DDS agent writes, from the same IDL (idl/foreign/, compiled by
 * Cyclone's idlc), so that what rotorguard-inference reads is the wire format
 * and not one library's view of it.
 *
 *   px4-cyclone-writer DOMAIN TOPIC RECORDS
 *
 * RECORDS is a file of fixed records that the test writes (little-endian,
 * packed): uint64 timestamp [us], float gyro_rad[3], float
 * accelerometer_m_s2[3], uint8 gyro_clipping, uint8 accelerometer_clipping.
 * They are written best effort (as the agent does), each at its timestamp's
 * offset from the first in real time, once a reader has matched (30 s at
 * most). Exit status 0 when every record was written. */
#include <dds/dds.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "SensorCombined.h"

#pragma pack(push, 1)
struct record {
  uint64_t timestamp_us;
  float gyro[3];
  float accel[3];
  uint8_t gyro_clipping;
  uint8_t accel_clipping;
};
#pragma pack(pop)

static int64_t now_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static void sleep_until(int64_t t_ns) {
  struct timespec t = {(time_t)(t_ns / 1000000000), (long)(t_ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) != 0) {
  }
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN TOPIC RECORDS\n", argv[0]);
    return 2;
  }
  FILE* f = fopen(argv[3], "rb");
  if (!f) {
    perror(argv[3]);
    return 2;
  }
  fseek(f, 0, SEEK_END);
  const long bytes = ftell(f);
  fseek(f, 0, SEEK_SET);
  const size_t n = (size_t)bytes / sizeof(struct record);
  struct record* records = malloc(n * sizeof(struct record) + 1);
  if (!records || fread(records, sizeof(struct record), n, f) != n) {
    fprintf(stderr, "%s: cannot read %zu records\n", argv[3], n);
    return 2;
  }
  fclose(f);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(-participant));
    return 1;
  }
  const dds_entity_t topic =
      dds_create_topic(participant, &px4_msgs_msg_dds__SensorCombined__desc, argv[2], NULL, NULL);
  /* The agent's QoS for PX4's publications: best effort, volatile, keep last;
   * XCDR1, what Fast DDS 2.x reads and writes. */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 5);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || writer < 0) {
    fprintf(stderr, "cannot create the topic or writer on %s\n", argv[2]);
    return 1;
  }
  dds_publication_matched_status_t st;
  const int64_t give_up = now_ns() + 30 * (int64_t)1000000000;
  for (;;) {
    dds_get_publication_matched_status(writer, &st);
    if (st.current_count > 0) break;
    if (now_ns() > give_up) {
      fprintf(stderr, "no reader of %s matched within 30 s\n", argv[2]);
      return 1;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  fprintf(stderr, "matched %d reader(s) of %s; writing %zu samples\n", (int)st.current_count, argv[2], n);
  const int64_t t0 = now_ns() + 200 * (int64_t)1000000; /* the reader's side settles on its match */
  size_t written = 0;
  for (size_t i = 0; i < n; ++i) {
    const struct record* r = &records[i];
    sleep_until(t0 + (int64_t)(r->timestamp_us - records[0].timestamp_us) * 1000);
    px4_msgs_msg_dds__SensorCombined_ s;
    memset(&s, 0, sizeof s);
    s.timestamp = r->timestamp_us;
    memcpy(s.gyro_rad, r->gyro, sizeof s.gyro_rad);
    memcpy(s.accelerometer_m_s2, r->accel, sizeof s.accelerometer_m_s2);
    s.gyro_integral_dt = 2000;
    s.accelerometer_integral_dt = 2000;
    s.gyro_clipping = r->gyro_clipping;
    s.accelerometer_clipping = r->accel_clipping;
    if (dds_write(writer, &s) == DDS_RETCODE_OK) ++written;
  }
  dds_sleepfor(DDS_MSECS(500));
  fprintf(stderr, "wrote %zu of %zu samples\n", written, n);
  dds_delete(participant);
  free(records);
  return written == n ? 0 : 1;
}
