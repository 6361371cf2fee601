#pragma once
// One sample's bytes as they travel on DDS: the 4-byte encapsulation header
// (plain CDR, this host's byte order - little-endian here) and the CDR code
// fastddsgen generated for the IDL struct. The DDS transport sends these
// bytes; an MCAP recording stores them, so a recorded message is the message
// on the wire.

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/NotEnoughMemoryException.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <string>
#include <utility>

#include "runtime/topic_type.h"

namespace sbw {

// Bytes needed for any sample of `type` (encapsulation included).
inline std::size_t max_encoded_cdr_size(const TopicType& type) {
  std::size_t size = type.max_cdr_size();
  size += eprosima::fastcdr::Cdr::alignment(size, 4);  // possible submessage alignment
  return size + 4;                                     // encapsulation
}

// Writes the encoded sample into buffer[0, capacity); returns its length, or
// 0 if it does not fit. `little_endian` reports the byte order used. The
// buffer is zeroed first: Fast CDR skips alignment padding without writing
// it, and a sample must always give the same bytes (a recording is compared
// byte for byte, sbw replay checks outputs that way).
inline std::size_t encode_cdr(const TopicType& type, const void* sample, char* buffer, std::size_t capacity,
                              bool* little_endian = nullptr) {
  std::memset(buffer, 0, std::min(capacity, max_encoded_cdr_size(type)));
  eprosima::fastcdr::FastBuffer fast(buffer, capacity);
  eprosima::fastcdr::Cdr ser(fast, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  if (little_endian != nullptr) *little_endian = ser.endianness() == eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS;
  try {
    ser.serialize_encapsulation();
    type.serialize(sample, ser);
  } catch (eprosima::fastcdr::exception::NotEnoughMemoryException&) {
    return 0;
  }
  return ser.getSerializedDataLength();
}

// The same bytes as encode_cdr, for a stream of samples (a recorder): one
// buffer and one serializer reused, and only the bytes the previous sample
// used zeroed again - a recorder encodes ten samples a step.
class CdrEncoder {
 public:
  CdrEncoder() : buffer_(4096, '\0'), fast_(buffer_.data() + 4, buffer_.size() - 4), cdr_(make()) {}
  // The encoded sample, valid until the next call.
  std::pair<const char*, std::size_t> encode(const TopicType& type, const void* sample) {
    if (max_encoded_cdr_size(type) > buffer_.size()) {
      buffer_.assign(max_encoded_cdr_size(type), '\0');
      fast_ = eprosima::fastcdr::FastBuffer(buffer_.data() + 4, buffer_.size() - 4);
      cdr_ = make();
      used_ = 0;
    }
    std::memset(buffer_.data(), 0, used_);
    // The encapsulation written here (plain CDR, this host's byte order) and
    // the struct after it by a serializer without one, aligned from the same
    // origin: the bytes of encode_cdr, without Fast CDR's per-call setup.
    buffer_[0] = 0;
    buffer_[1] = eprosima::fastcdr::Cdr::DEFAULT_ENDIAN == eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS ? 1 : 0;
    cdr_->reset();
    type.serialize(sample, *cdr_);
    used_ = 4 + cdr_->getSerializedDataLength();
    return {buffer_.data(), used_};
  }

 private:
  std::unique_ptr<eprosima::fastcdr::Cdr> make() {
    return std::make_unique<eprosima::fastcdr::Cdr>(fast_, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                                                    eprosima::fastcdr::Cdr::CORBA_CDR);
  }
  std::string buffer_;
  eprosima::fastcdr::FastBuffer fast_;
  std::unique_ptr<eprosima::fastcdr::Cdr> cdr_;
  std::size_t used_ = 0;
};

}  // namespace sbw
