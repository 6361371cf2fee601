// A participant that is not part of a run, for the security tests
// (tests/security_test.cc): it joins the run's DDS domain, subscribes to every
// topic of the deployment and, optionally, tries to steer the wheels the way
// an attacker who read the samples would - Actuation samples with the run's
// header (run id and deployment hash computed from the deployment, as if
// copied from a sample) and u = U N m for the coming steps.
//
//   dds_intruder DEPLOYMENT --domain N --seconds S [--as PROCESS] [--publish-actuation U]
//                [--try-publish TOPIC] [--security-dir DIR] [--duration S] [--blind]
//
// --blind       : never copy the header from samples: forge it from the
//                 deployment alone (run id from hash and seed, --duration as
//                 the run was launched with), cycling through every step of
//                 the run, N steps per millisecond (--per-ms, 5 by default;
//                 50 is a flood: the run must not stall on it).
// --as PROCESS  : use that process's identity and permissions (security on);
//                 without it the participant has no credentials at all.
// --try-publish : only try to create a writer of TOPIC; exit 0 if created, 3 if refused.
// Prints one line per topic: "received TOPIC COUNT", then "injected N matched M"
// (M: readers of the run that matched the forged writer).
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fmt/format.h>

#include <chrono>
#include <map>
#include <string>
#include <thread>

#include "builtin/builtin.h"
#include "launch/process_planner.h"
#include "dds/dds_security.h"
#include "dds/erased_topic_type.h"
#include "deployment/deployment.h"
#include "runtime/registry.h"
#include "runtime/topics.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr,
               "usage: dds_intruder DEPLOYMENT --domain N --seconds S [--as PROCESS] "
               "[--publish-actuation U] [--try-publish TOPIC]\n");
    return 2;
  }
  std::string deployment = argv[1], as, try_publish, security_dir, duration;
  bool blind = false;
  int64_t domain = 0, per_ms = 5;
  double seconds = 5, inject_u = 0;
  bool inject = false;
  for (int i = 2; i < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--blind") {
      blind = true;
      --i;
      continue;
    }
    if (i + 1 >= argc) return fmt::print(stderr, "{} needs a value\n", k), 2;
    const std::string v = argv[i + 1];
    if (k == "--domain")
      domain = std::stoll(v);
    else if (k == "--seconds")
      seconds = std::stod(v);
    else if (k == "--as")
      as = v;
    else if (k == "--publish-actuation")
      inject = true, inject_u = std::stod(v);
    else if (k == "--try-publish")
      try_publish = v;
    else if (k == "--security-dir")
      security_dir = v;
    else if (k == "--duration")
      duration = v;
    else if (k == "--per-ms")
      per_ms = std::stoll(v);
    else
      return fmt::print(stderr, "unknown option {}\n", k), 2;
  }
  sbw::Overrides overrides = {sbw::set_domain_id(domain)};
  if (!security_dir.empty()) overrides.push_back(sbw::Override("dds.security.directory", security_dir));
  if (!duration.empty()) overrides.push_back(sbw::Override("duration", duration));
  const sbw::Deployment d = sbw::load_deployment(deployment, sbw::builtin_components(), overrides);
  const sbw::DeploymentTopics topics = sbw::map_topics(d, sbw::builtin_components());

  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.name("intruder");
  pq.wire_protocol().participant_id = 60;  // far from the run's 0..N-1
  auto& builtin = pq.wire_protocol().builtin;
  builtin.avoid_builtin_multicast = true;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(Locator_t());
  for (int id = 0; id < static_cast<int>(d.processes().size()); ++id) {
    Locator_t loc;
    IPLocator::setIPv4(loc, "127.0.0.1");
    loc.port = static_cast<uint32_t>(7400 + 250 * domain + 10 + 2 * id);
    builtin.initialPeersList.push_back(loc);
  }
  builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(0, 200000000);
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pq.transport().user_transports.push_back(udp);
  if (!as.empty()) {
    sbw::DdsSecurity s = d.dds.security;
    sbw::apply_security(s, as, pq);
  }
  fdds::DomainParticipant* p =
      fdds::DomainParticipantFactory::get_instance()->create_participant(static_cast<fdds::DomainId_t>(domain), pq);
  if (p == nullptr) return fmt::print(stderr, "intruder: no participant\n"), 4;
  fdds::Publisher* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);

  std::map<std::string, fdds::Topic*> dds_topics;
  auto topic = [&](const std::string& name, const sbw::TopicType& type) {
    if (!dds_topics.count(name)) {
      fdds::TypeSupport ts(new sbw::ErasedTopicDataType(type));
      ts.register_type(p);
      dds_topics[name] = p->create_topic("sbw_" + name, type.idl_name(), fdds::TOPIC_QOS_DEFAULT);
    }
    return dds_topics[name];
  };
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.data_sharing().off();
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  rq.data_sharing().off();

  if (!try_publish.empty()) {
    auto it = topics.producer.find(try_publish);
    if (it == topics.producer.end()) return fmt::print(stderr, "no topic {}\n", try_publish), 2;
    fdds::DataWriter* w = pub->create_datawriter(topic(try_publish, *it->second.type), wq);
    fmt::print("writer of {}: {}\n", try_publish, w != nullptr ? "created" : "refused");
    p->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
    return w != nullptr ? 0 : 3;
  }

  std::map<std::string, fdds::DataReader*> readers;
  std::map<std::string, int64_t> received;
  for (const auto& [name, producer] : topics.producer) {
    readers[name] = sub->create_datareader(topic(name, *producer.type), rq);
    received[name] = 0;
  }
  const sbw::TopicType& actuation_type = *topics.producer.at("actuation").type;
  fdds::DataWriter* writer = inject ? pub->create_datawriter(topic("actuation", actuation_type), wq) : nullptr;
  if (inject && writer == nullptr) fmt::print("writer of actuation: refused\n");
  if (writer != nullptr) fmt::print("publishing forged actuation samples\n");
  std::fflush(stdout);

  sbw::msg::Actuation forged;
  forged.header().run_id(d.run_id);
  forged.header().deployment_hash(d.hash);
  forged.header().producer("fault_injector");
  forged.u(inject_u);
  forged.eta(1.0);
  int64_t newest_seen = -1, injected = 0, iteration = 0, blind_next = 0;
  const eprosima::fastrtps::rtps::GuidPrefix_t self = p->guid().guidPrefix;
  // Readers of the run matched by the forged writer, ever: the total minus
  // this participant's own actuation reader, which matches its writer too
  // (get_matched_subscriptions is not implemented in Fast DDS 2.9).
  int64_t matched = 0;
  auto count_matched = [&] {
    if (writer == nullptr) return;
    fdds::PublicationMatchedStatus status{};
    writer->get_publication_matched_status(status);
    matched = std::max<int64_t>(matched, status.total_count - 1);
  };
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    for (auto& [name, r] : readers) {
      if (r == nullptr) continue;
      void* sample = topics.producer.at(name).type->create();
      fdds::SampleInfo info;
      while (r->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || info.sample_identity.writer_guid().guidPrefix == self) continue;  // not our own
        if (received[name]++ == 0)
          fmt::print("first {} sample after {:.3f} s\n", name,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (name == "actuation") {
          // Copy the header as an attacker would: run id and deployment hash from the sample.
          const sbw::msg::SampleHeader& h = topics.producer.at(name).type->header(sample);
          if (!blind) {
            newest_seen = std::max(newest_seen, h.step());
            forged.header().run_id(h.run_id());
            forged.header().deployment_hash(h.deployment_hash());
          }
        }
      }
      topics.producer.at(name).type->destroy(sample);
    }
    if (writer != nullptr) {
      // The coming steps: right after the newest one seen (what an attacker
      // who reads the samples does), or - blind - the first steps of the run.
      if (blind) {
        for (int64_t i = 0; i < per_ms; ++i, ++blind_next) {
          forged.header().step(blind_next % d.steps);
          if (writer->write(&forged)) ++injected;
        }
      } else {
        for (int64_t k = newest_seen + 1; k <= newest_seen + 20; ++k) {
          forged.header().step(k);
          if (writer->write(&forged)) ++injected;
        }
      }
    }
    if (++iteration % 20 == 0) count_matched();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  count_matched();

  for (const auto& [name, n] : received) fmt::print("received {} {}\n", name, n);
  fmt::print("injected {} matched {}\n", injected, matched);
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
