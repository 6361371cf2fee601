/* A Cyclone DDS participant outside the run: built only
 * from idl/sbw_topics.idl (idlc) and Cyclone's C API, it reads the
 * measurement and plant_state topics of a live `sbw launch` and prints every
 * sample it gets, one line each, "TOPIC STEP VALUE..." with %.17g, so the
 * test can compare them with the run's recording.csv.
 *
 * Usage: cyclone_listener OUT_FILE LAST_STEP TIMEOUT_S
 * Exits 0 once it has the sample of LAST_STEP on both topics, 1 on timeout.
 * Configure Cyclone with CYCLONEDDS_URI (docs/interop.md); the domain is the
 * one in that configuration. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dds/dds.h"
#include "sbw_topics.h"

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static dds_entity_t reader_of(dds_entity_t participant, const char* name, const dds_topic_descriptor_t* desc) {
  dds_entity_t topic = dds_create_topic(participant, desc, name, NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "cyclone_listener: topic %s: %s\n", name, dds_strretcode(-topic));
    exit(2);
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "cyclone_listener: reader %s: %s\n", name, dds_strretcode(-reader));
    exit(2);
  }
  return reader;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: cyclone_listener OUT_FILE LAST_STEP TIMEOUT_S\n");
    return 2;
  }
  FILE* out = fopen(argv[1], "w");
  if (out == NULL) {
    perror(argv[1]);
    return 2;
  }
  const long long last = atoll(argv[2]);
  const double timeout = atof(argv[3]);
  dds_entity_t participant = dds_create_participant(DDS_DOMAIN_DEFAULT, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "cyclone_listener: participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  dds_entity_t measurement = reader_of(participant, "sbw_measurement", &sbw_msg_Measurement_desc);
  dds_entity_t plant = reader_of(participant, "sbw_plant_state", &sbw_msg_PlantState_desc);
  fprintf(stderr, "cyclone_listener: reading sbw_measurement and sbw_plant_state\n");
  int have_measurement = 0, have_plant = 0;
  const double start = now_s();
  while (!(have_measurement && have_plant)) {
    if (now_s() - start > timeout) {
      fprintf(stderr, "cyclone_listener: timeout after %.0f s (last step seen: measurement %d, plant_state %d)\n",
              timeout, have_measurement, have_plant);
      fclose(out);
      dds_delete(participant);
      return 1;
    }
    void* samples[64] = {0};
    dds_sample_info_t infos[64];
    int n = dds_take(measurement, samples, infos, 64, 64);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const sbw_msg_Measurement* m = samples[i];
      fprintf(out, "measurement %lld %.17g\n", (long long)m->header.step, m->y);
      if (m->header.step >= last) have_measurement = 1;
    }
    if (n > 0) dds_return_loan(measurement, samples, n);
    void* psamples[64] = {0};
    n = dds_take(plant, psamples, infos, 64, 64);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const sbw_msg_PlantState* p = psamples[i];
      fprintf(out, "plant_state %lld %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", (long long)p->header.step,
              p->delta_f, p->beta, p->yaw_rate, p->delta_f_dot, p->tau_motor, p->tau_align, p->tau_friction,
              p->disturbance);
      if (p->header.step >= last) have_plant = 1;
    }
    if (n > 0) dds_return_loan(plant, psamples, n);
    dds_sleepfor(DDS_MSECS(2));
  }
  fclose(out);
  dds_delete(participant);
  return 0;
}
