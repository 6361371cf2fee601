#pragma once
// DDS Security for a participant of a run (docs/security.md): the builtin
// PKI-DH authentication, Access-Permissions access control and AES-GCM-GMAC
// cryptography plugins of Fast DDS, configured from `dds.security` and the
// files `sbw security init` made (dds/security_files.h).

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "deployment/deployment.h"

namespace sbw {

// Adds the security properties of `process` to `qos`. Throws
// std::runtime_error naming the process and the file when a file is missing
// or unreadable, before DDS sees it.
void apply_security(const DdsSecurity& security, const std::string& process,
                    eprosima::fastdds::dds::DomainParticipantQos& qos);

// Why DDS refused the participant of `process` under security: checks the
// certificate against the CA and its validity with `openssl`, and the
// permissions document's signature. Returns a sentence naming the files.
std::string diagnose_security_failure(const DdsSecurity& security, const std::string& process);

// The reason a writer (publish) or reader of `topic` could not be created
// when security is on: the process's permissions do not cover it.
std::string permissions_hint(const DdsSecurity& security, const std::string& process, const std::string& dds_topic,
                             bool publish);

}  // namespace sbw
