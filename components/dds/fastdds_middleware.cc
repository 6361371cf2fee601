#include "dds/fastdds_middleware.h"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <functional>
#include <stdexcept>
#include <vector>

#include "dds/dds_security.h"
#include "dds/erased_topic_type.h"

namespace sbw {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

Duration_t seconds(double s) {
  const double whole = std::floor(s);
  return Duration_t(static_cast<int32_t>(whole), static_cast<uint32_t>((s - whole) * 1e9));
}

// The run-id filter of every reader (middleware.h): a custom content filter,
// which Fast DDS evaluates on each serialized sample where it is received,
// before the reader's history. Every topic type begins with its header and
// the header with its run id: the 8 bytes after the 4-byte encapsulation.
constexpr const char* kRunIdFilterClass = "SBW_RUN_ID";

class RunIdFilter final : public dds::IContentFilter {
 public:
  RunIdFilter(uint64_t run_id, std::atomic<int64_t>& discarded) : run_id_(run_id), discarded_(discarded) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    if (payload.length >= 12) {
      const bool little_endian = (payload.data[1] & 1) != 0;  // CDR_LE 0x0001, CDR_BE 0x0000
      uint64_t id = 0;
      for (int i = 0; i < 8; ++i) id |= static_cast<uint64_t>(payload.data[4 + (little_endian ? i : 7 - i)]) << (8 * i);
      if (id == run_id_) return true;
    }
    discarded_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

 private:
  const uint64_t run_id_;
  std::atomic<int64_t>& discarded_;
};

// Makes the filters from their expression: the run id, in decimal.
class RunIdFilterFactory final : public dds::IContentFilterFactory {
 public:
  explicit RunIdFilterFactory(std::atomic<int64_t>& discarded) : discarded_(discarded) {}
  ReturnCode_t create_content_filter(const char*, const char*, const dds::TopicDataType*, const char* expression,
                                     const ParameterSeq&, dds::IContentFilter*& filter) override {
    if (expression == nullptr)
      return filter != nullptr ? ReturnCode_t::RETCODE_OK : ReturnCode_t::RETCODE_BAD_PARAMETER;
    char* end = nullptr;
    const uint64_t run_id = std::strtoull(expression, &end, 10);
    if (end == expression || *end != '\0') return ReturnCode_t::RETCODE_BAD_PARAMETER;
    delete static_cast<RunIdFilter*>(filter);
    filter = new RunIdFilter(run_id, discarded_);
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char*, dds::IContentFilter* filter) override {
    delete static_cast<RunIdFilter*>(filter);
    return ReturnCode_t::RETCODE_OK;
  }

 private:
  std::atomic<int64_t>& discarded_;
};

class FastDdsWriter final : public MiddlewareWriter {
 public:
  explicit FastDdsWriter(dds::DataWriter* writer) : writer_(writer) {}
  // Fast DDS 2.9: write(void*) returns bool (true = written), not a ReturnCode_t.
  bool write(const void* sample) override { return writer_->write(const_cast<void*>(sample)); }
  int matched_readers() override {
    dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }
  void wait_for_acknowledgments(double s) override { writer_->wait_for_acknowledgments(seconds(std::max(0.0, s))); }

 private:
  dds::DataWriter* writer_;  // owned by the participant
};

// A reader's listener. It belongs to the middleware, not to the reader's
// wrapper: Fast DDS may still be calling it while a wrapper goes, and it
// must live as long as the participant.
class SampleListener final : public dds::DataReaderListener {
 public:
  std::function<void()> callback;
  void on_data_available(dds::DataReader*) override { callback(); }
};

class FastDdsReader final : public MiddlewareReader {
 public:
  FastDdsReader(dds::DataReader* reader, SampleListener& listener) : reader_(reader), listener_(listener) {
    reader_->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available());
    waitset_.attach_condition(reader_->get_statuscondition());
  }
  ~FastDdsReader() override { waitset_.detach_condition(reader_->get_statuscondition()); }
  bool take(void* sample) override {
    dds::SampleInfo info;
    while (reader_->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) return true;
    return false;
  }
  void wait(double s) override {
    dds::ConditionSeq active;
    waitset_.wait(active, seconds(std::max(0.0, s)));
  }
  WriterMatch matched_writers() override {
    dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return {st.current_count, st.total_count};
  }
  void on_samples(std::function<void()> callback) override {
    listener_.callback = std::move(callback);
    reader_->set_listener(&listener_, dds::StatusMask::data_available());
  }

 private:
  dds::DataReader* reader_;   // owned by the participant
  SampleListener& listener_;  // owned by the middleware
  dds::WaitSet waitset_;
};

class FastDdsMiddleware final : public Middleware {
 public:
  FastDdsMiddleware(const DdsSettings& settings, const ProcessPlan& plan)
      : settings_(settings),
        self_(plan.self),
        peer_count_(plan.peers.size()),
        realtime_(plan.realtime),
        run_id_(plan.run_id),
        run_id_filters_(discarded_) {
    const DdsSettings& s = settings;
    dds::DomainParticipantQos pq = dds::PARTICIPANT_QOS_DEFAULT;
    pq.name(plan.self);
    pq.wire_protocol().participant_id = plan.index;
    auto& builtin = pq.wire_protocol().builtin;
    builtin.discovery_config.leaseDuration = seconds(s.effective_lease());
    builtin.discovery_config.leaseDuration_announcementperiod = seconds(s.effective_lease() / 4);
    builtin.avoid_builtin_multicast = true;
    // An unset locator makes Fast DDS use unicast metatraffic only (no multicast locators).
    builtin.metatrafficUnicastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(Locator_t());
    for (const ProcessPeer& peer : plan.peers) {
      Locator_t loc;
      IPLocator::setIPv4(loc, peer.address);
      loc.port = metatraffic_unicast_port(s.domain_id, peer.index);
      builtin.initialPeersList.push_back(loc);
    }
    for (const std::string& extra : s.extra_peers) {  // "IPv4:PORT", checked by the deployment
      const std::size_t colon = extra.rfind(':');
      Locator_t loc;
      IPLocator::setIPv4(loc, extra.substr(0, colon));
      loc.port = static_cast<uint32_t>(std::stoul(extra.substr(colon + 1)));
      builtin.initialPeersList.push_back(loc);
    }
    pq.transport().use_builtin_transports = false;
    // Not in real time: a process killed while it held a lock in another
    // process's shared-memory port (pushing to it, or waiting on its own)
    // leaves that lock taken, and every sender to the port then waits on it
    // (a timed lock, 1 s here) until the watchdog below declares the port dead:
    // 10 s in which the plant did not step and the recorder got nothing from
    // it (docs/benchmarks/distributed-experiments.md, "A killed peer's shared-memory lock").
    // Real time never waits for a peer; UDP has no lock shared with one.
    if (s.shared_memory && !realtime_) {
      auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
      // Fast DDS's SHM watchdog marks a port dead for good when its listener
      // thread has not woken for this long (default 1 s) - a SIGSTOP or a
      // long preemption of a reader would leave it deaf for the rest of the
      // run. Dead peers are the lease's and the input timeout's business, so
      // the watchdog must tolerate any stall they tolerate, and some: a process
      // resumed after a longer stall must find its ports intact to fail cleanly
      // (the launcher removes a run's ports at its end).
      const double tolerated_stall = std::max(s.input_timeout, s.effective_lease());
      shm->healthy_check_timeout_ms(
          static_cast<uint32_t>(std::min(std::max(2.0 * tolerated_stall, 10.0), 3600.0) * 1000));
      pq.transport().user_transports.push_back(shm);
    }
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back(plan.address);
    pq.transport().user_transports.push_back(udp);

    if (s.security.enabled) apply_security(s.security, plan.self, pq);

    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<dds::DomainId_t>(s.domain_id), pq);
    if (participant_ == nullptr && s.security.enabled)
      throw std::runtime_error(fmt::format("DDS security refused the participant of '{}': {}", plan.self,
                                           diagnose_security_failure(s.security, plan.self)));
    if (participant_ == nullptr)
      throw std::runtime_error(fmt::format("DDS: cannot create the participant of '{}' on domain {} (address {})",
                                           plan.self, s.domain_id, plan.address));
    if (participant_->register_content_filter_factory(kRunIdFilterClass, &run_id_filters_) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error(fmt::format("DDS: cannot register the run-id filter of '{}'", plan.self));
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }

  ~FastDdsMiddleware() override {
    // Readers detach their wait sets first (they are destroyed before us).
    if (participant_ != nullptr) {
      participant_->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  std::string name() const override { return "fastdds"; }
  int64_t foreign_samples_discarded() const override { return discarded_.load(std::memory_order_relaxed); }

  std::unique_ptr<MiddlewareWriter> create_writer(const std::string& topic_name, const TopicType& type,
                                                  TopicKind kind) override {
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.reliability().max_blocking_time = seconds(settings_.input_timeout);
    q.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
    q.reliable_writer_qos().times.heartbeatPeriod = seconds(0.1);
    // The readers' run-id filters are evaluated by the readers only. On the
    // writer (Fast DDS's default) they gain nothing - every sample of ours
    // passes them - and Fast DDS 2.x serializes a filter there without the
    // lock a reader leaving takes: a process wrote into a dead peer's filter
    // and died of SIGSEGV (ContentFilterInfo::cdr_serialize in write()).
    q.writer_resource_limits().reader_filters_allocation.maximum = 0;
    data_sharing(q, kind);
    if (kind == TopicKind::kProgress) {
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    } else {
      data_limits(q);
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    }
    dds::DataWriter* w = publisher_->create_datawriter(topic(topic_name, type), q);
    if (w == nullptr) throw std::runtime_error(refused(topic_name, true));
    return std::make_unique<FastDdsWriter>(w);
  }

  std::unique_ptr<MiddlewareReader> create_reader(const std::string& topic_name, const TopicType& type,
                                                  TopicKind kind) override {
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    data_sharing(q, kind);
    if (kind == TopicKind::kProgress) {
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
      q.resource_limits().max_instances = 1;
      q.resource_limits().max_samples = progress_limit();
      q.resource_limits().max_samples_per_instance = progress_limit();
    } else {
      data_limits(q);
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    }
    dds::DataReader* r = subscriber_->create_datareader(filtered_topic(topic_name, type), q);
    if (r == nullptr) throw std::runtime_error(refused(topic_name, false));
    listeners_.push_back(std::make_unique<SampleListener>());
    return std::make_unique<FastDdsReader>(r, *listeners_.back());
  }

 private:
  // Real time: the newest samples only, so that no reader holds a write back
  // (middleware.h, kRealtimeDataHistory).
  template <class Qos>
  void data_limits(Qos& q) const {
    q.history().kind = realtime_ ? dds::KEEP_LAST_HISTORY_QOS : dds::KEEP_ALL_HISTORY_QOS;
    if (realtime_) q.history().depth = kRealtimeDataHistory;
    q.resource_limits().max_samples = kDataHistory;
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples_per_instance = kDataHistory;
  }
  int32_t progress_limit() const { return 64 * static_cast<int32_t>(peer_count_ + 1); }
  // dds.data_sharing: data topics through Fast DDS's shared-memory
  // data-sharing between processes of one host (automatic: used where both
  // ends can); run control never. Not in real time, like the shared-memory
  // transport (constructor): a writer notifies each reader under a mutex in
  // that reader's segment, which a reader killed at the wrong moment keeps
  // (the mechanism seen for the transport; assumed for this).
  template <class Qos>
  void data_sharing(Qos& q, TopicKind kind) const {
    if (settings_.data_sharing && kind == TopicKind::kData && !realtime_)
      q.data_sharing().automatic();
    else
      q.data_sharing().off();
  }

  dds::Topic* topic(const std::string& name, const TopicType& type) {
    auto it = types_.find(type.idl_name());
    if (it == types_.end()) {
      dds::TypeSupport ts(new ErasedTopicDataType(type));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("DDS: cannot register type " + type.idl_name());
      it = types_.emplace(type.idl_name(), ts).first;
    }
    const std::string dds_name = "sbw_" + name;
    if (dds::TopicDescription* d = participant_->lookup_topicdescription(dds_name)) return static_cast<dds::Topic*>(d);
    dds::Topic* t = participant_->create_topic(dds_name, it->second.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("DDS: cannot create topic " + dds_name);
    return t;
  }

  // What a reader reads: the topic through this run's run-id filter.
  dds::ContentFilteredTopic* filtered_topic(const std::string& name, const TopicType& type) {
    dds::Topic* related = topic(name, type);
    const std::string filtered_name = "sbw_" + name + "_of_this_run";
    if (dds::TopicDescription* d = participant_->lookup_topicdescription(filtered_name))
      return static_cast<dds::ContentFilteredTopic*>(d);
    dds::ContentFilteredTopic* t = participant_->create_contentfilteredtopic(
        filtered_name, related, std::to_string(run_id_), {}, kRunIdFilterClass);
    if (t == nullptr) throw std::runtime_error("DDS: cannot create the run-id filter of topic sbw_" + name);
    return t;
  }

  std::string refused(const std::string& topic_name, bool publish) const {
    return settings_.security.enabled
               ? permissions_hint(settings_.security, self_, "sbw_" + topic_name, publish)
               : fmt::format("DDS: cannot create the {} of topic sbw_{}", publish ? "writer" : "reader", topic_name);
  }

  const DdsSettings settings_;
  const std::string self_;
  const std::size_t peer_count_;
  const bool realtime_;
  const uint64_t run_id_;
  std::atomic<int64_t> discarded_{0};
  RunIdFilterFactory run_id_filters_;  // outlives the participant (destructor body)
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, dds::TypeSupport> types_;
  std::vector<std::unique_ptr<SampleListener>> listeners_;  // outlive the participant's readers (destructor body)
};

}  // namespace

std::unique_ptr<Middleware> create_fastdds_middleware(const DdsSettings& settings, const ProcessPlan& plan) {
  return std::make_unique<FastDdsMiddleware>(settings, plan);
}

}  // namespace sbw
