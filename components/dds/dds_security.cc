#include "dds/dds_security.h"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

#include "runtime/command.h"
#include "dds/security_files.h"

namespace sbw {
namespace {

void require_readable(const std::string& process, const std::string& what, const std::string& path,
                      const DdsSecurity& s) {
  std::ifstream f(path);
  if (!f)
    throw std::runtime_error(fmt::format(
        "DDS security: process '{}': {} {} is missing or unreadable (security directory {}; make the files with "
        "`sbw security init DEPLOYMENT`)",
        process, what, path, s.resolved_directory));
}

std::string first_line(const std::string& text) {
  const std::size_t end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

}  // namespace

void apply_security(const DdsSecurity& s, const std::string& process,
                    eprosima::fastdds::dds::DomainParticipantQos& qos) {
  const SecurityFiles f = security_files(s.resolved_directory, process, s.protection);
  require_readable(process, "the CA certificate", f.ca_certificate, s);
  require_readable(process, "the identity certificate", f.certificate, s);
  require_readable(process, "the private key", f.private_key, s);
  require_readable(process, "the governance document", f.governance, s);
  require_readable(process, "the permissions document", f.permissions, s);
  auto& props = qos.properties().properties();
  auto set = [&](const std::string& name, const std::string& value) { props.emplace_back(name, value); };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(auth + "identity_ca", "file://" + f.ca_certificate);
  set(auth + "identity_certificate", "file://" + f.certificate);
  set(auth + "private_key", "file://" + f.private_key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(access + "permissions_ca", "file://" + f.ca_certificate);
  set(access + "governance", "file://" + f.governance);
  set(access + "permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

std::string diagnose_security_failure(const DdsSecurity& s, const std::string& process) {
  const SecurityFiles f = security_files(s.resolved_directory, process, s.protection);
  const CommandResult verify = run_command({"openssl", "verify", "-CAfile", f.ca_certificate, f.certificate});
  if (verify.exit_code != 0)
    return fmt::format("the identity certificate {} does not verify against the CA {}: {}", f.certificate,
                       f.ca_certificate, first_line(verify.output));
  const CommandResult key_cert = run_command({"openssl", "x509", "-noout", "-pubkey", "-in", f.certificate});
  const CommandResult key_priv = run_command({"openssl", "pkey", "-pubout", "-in", f.private_key});
  if (key_cert.exit_code != 0 || key_priv.exit_code != 0 || key_cert.output != key_priv.output)
    return fmt::format("the private key {} does not belong to the certificate {}", f.private_key, f.certificate);
  for (const std::string& doc : {f.governance, f.permissions}) {
    const CommandResult signed_by_ca =
        run_command({"openssl", "smime", "-verify", "-in", doc, "-CAfile", f.ca_certificate, "-out", "/dev/null"});
    if (signed_by_ca.exit_code != 0)
      return fmt::format("{} is not signed by the CA {} (or is damaged): {}", doc, f.ca_certificate,
                         first_line(signed_by_ca.output));
  }
  return fmt::format(
      "the certificate {} verifies and {}, {} are signed by the CA: check that the permissions' subject and "
      "validity match the certificate (`sbw security init` again)",
      f.certificate, f.governance, f.permissions);
}

std::string permissions_hint(const DdsSecurity& s, const std::string& process, const std::string& dds_topic,
                             bool publish) {
  return fmt::format("DDS security: the permissions of process '{}' ({}) do not allow it to {} '{}'", process,
                     security_files(s.resolved_directory, process, s.protection).permissions,
                     publish ? "publish" : "subscribe to", dds_topic);
}

}  // namespace sbw
