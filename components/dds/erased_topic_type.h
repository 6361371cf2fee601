#pragma once
// DDS type support for any topic type of the runtime (runtime/topic_type.h).

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/NotEnoughMemoryException.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <functional>

#include "runtime/cdr_encoding.h"
#include "runtime/topic_type.h"

namespace sbw {

// DDS type support for any topic type: the CDR code generated for the IDL
// struct, with the encapsulation header in front, as fastddsgen's own
// PubSubTypes write it (same type name, same bytes on the wire).
class ErasedTopicDataType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit ErasedTopicDataType(const TopicType& type) : type_(type) {
    setName(type.idl_name().c_str());
    m_typeSize = static_cast<uint32_t>(max_encoded_cdr_size(type));
    m_isGetKeyDefined = false;  // no keys: one instance per topic
  }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    bool little_endian = true;
    const std::size_t n =
        encode_cdr(type_, data, reinterpret_cast<char*>(payload->data), payload->max_size, &little_endian);
    if (n == 0) return false;
    payload->encapsulation = little_endian ? CDR_LE : CDR_BE;
    payload->length = static_cast<uint32_t>(n);
    return true;
  }

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->length);
      eprosima::fastcdr::Cdr deser(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
      deser.read_encapsulation();
      payload->encapsulation = deser.endianness() == eprosima::fastcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
      type_.deserialize(deser, data);
    } catch (eprosima::fastcdr::exception::Exception&) {
      return false;  // a malformed sample: not delivered
    }
    return true;
  }

  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [this, data]() -> uint32_t { return static_cast<uint32_t>(type_.cdr_size(data)) + 4u; };
  }
  // Every IDL type of the project is bounded (bounded strings and arrays;
  // max_cdr_size() is its bound): what Fast DDS's data-sharing requires.
  bool is_bounded() const override { return true; }
  void* createData() override { return type_.create(); }
  void deleteData(void* data) override { type_.destroy(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }

 private:
  const TopicType& type_;
};

}  // namespace sbw
