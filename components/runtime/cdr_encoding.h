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

}  // namespace sbw
