#include "launch/security_init.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "launch/process_planner.h"
#include "runtime/atomic_file.h"
#include "runtime/command.h"
#include "dds/security_files.h"

namespace sbw {
namespace {

namespace fs = std::filesystem;

void openssl(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  const CommandResult r = run_command(argv);
  if (r.exit_code != 0)
    throw std::runtime_error(
        fmt::format("security init: `openssl {}` failed (exit {}): {}", fmt::join(args, " "), r.exit_code, r.output));
}

void write_file(const std::string& path, const std::string& text) { write_file_atomically(path, text); }

std::string iso_time(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

// Every DDS domain id the transport accepts (0..232): the files do not depend
// on --domain-id.
constexpr const char* kDomains = "<domains><id_range><min>0</min><max>232</max></id_range></domains>";

// encrypt: payloads, submessages (metadata: data, heartbeats, acknacks),
// discovery and liveliness encrypted with AES-GCM; sign: the same with GMAC,
// except that the payload is protected through its submessage only (Fast DDS
// 2.9 never matches endpoints with data_protection_kind SIGN);
// none: authentication and access control only. Whole-message (rtps)
// protection stays off in every level: on top of the others it only hides
// the RTPS headers, at a cost in step time (docs/security.md).
std::string governance_xml(const std::string& protection) {
  const std::string kind = protection == "encrypt" ? "ENCRYPT" : protection == "sign" ? "SIGN" : "NONE";
  const std::string data_kind = protection == "encrypt" ? "ENCRYPT" : "NONE";
  return fmt::format(R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      {domains}
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>{kind}</discovery_protection_kind>
      <liveliness_protection_kind>{kind}</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>{kind}</metadata_protection_kind>
          <data_protection_kind>{data_kind}</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)",
                     fmt::arg("domains", kDomains), fmt::arg("kind", kind), fmt::arg("data_kind", data_kind));
}

std::string topic_list(const std::vector<std::string>& topics) {
  std::string out;
  for (const std::string& t : topics) out += fmt::format("<topic>{}</topic>", t);
  return out;
}

}  // namespace

std::string permissions_xml(const std::string& subject, const std::vector<std::string>& publish,
                            const std::vector<std::string>& subscribe, const std::string& not_before,
                            const std::string& not_after) {
  return fmt::format(R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{subject}">
      <subject_name>{subject}</subject_name>
      <validity><not_before>{nb}</not_before><not_after>{na}</not_after></validity>
      <allow_rule>
        {domains}
        <publish><topics>{pub}</topics></publish>
        <subscribe><topics>{sub}</topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)",
                     fmt::arg("subject", subject), fmt::arg("nb", not_before), fmt::arg("na", not_after),
                     fmt::arg("domains", kDomains), fmt::arg("pub", topic_list(publish)),
                     fmt::arg("sub", topic_list(subscribe)));
}

namespace {

// The nearest existing directory at or above `path` (git needs one to run in).
fs::path existing_ancestor(fs::path path) {
  path = fs::absolute(path).lexically_normal();
  std::error_code ec;
  while (!path.empty() && !fs::is_directory(path, ec) && path != path.root_path()) path = path.parent_path();
  return path;
}

// Private keys must not be one `git add .` away from a commit: a directory
// inside a git work tree that git does not ignore is refused unless forced.
// Without git installed there is no work tree to protect.
void refuse_tracked_directory(const std::string& dir, bool force) {
  if (force) return;
  const std::string from = existing_ancestor(dir).string();
  const CommandResult top = run_command({"git", "-C", from, "rev-parse", "--show-toplevel"});
  if (top.exit_code != 0) return;  // not in a work tree (or no git)
  const CommandResult ignored = run_command({"git", "-C", from, "check-ignore", "-q", fs::absolute(dir).string()});
  if (ignored.exit_code == 0) return;
  throw ConfigError(fmt::format(
      "security init: {} is inside the git work tree {} and not ignored by it: the private keys could be committed. "
      "Point dds.security.directory outside it or at an ignored path (the shipped deployments use runs/security/), "
      "or pass --force",
      dir, top.output.substr(0, top.output.find('\n'))));
}

}  // namespace

SecurityInitResult init_security(const Deployment& d, const ComponentRegistry& registry,
                                 const SecurityInitOptions& options) {
  const std::string dir = d.dds.security.resolved_directory;
  refuse_tracked_directory(dir, options.force);
  const SecurityFiles ca = security_files(dir, "");
  if (!options.force && fs::exists(ca.ca_certificate))
    throw ConfigError(fmt::format(
        "security init: {} already holds a CA ({}); --force makes a new CA and new identities (copy the directory "
        "to every host again)",
        dir, ca.ca_certificate));
  std::error_code ec;
  if (options.force && fs::is_directory(dir)) {
    // Only the files init makes: a stale identity of a process that left the
    // deployment would still be trusted by nothing, but must not linger.
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".pem" || ext == ".p7s" || ext == ".xml" || ext == ".csr" || ext == ".srl") fs::remove(e.path(), ec);
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("security init: cannot create {}: {}", dir, ec.message()));
  chmod(dir.c_str(), 0700);  // private keys inside

  const std::string days = std::to_string(options.valid_days);
  openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", ca.ca_key});
  openssl({"req", "-new", "-x509", "-key", ca.ca_key, "-out", ca.ca_certificate, "-days", days, "-subj",
           fmt::format("/O=sbw/CN=sbw development CA {}", d.name)});

  for (const std::string level : {"encrypt", "sign", "none"}) {
    const std::string src = dir + "/governance-" + level + ".xml";
    write_file(src, governance_xml(level));
    openssl({"smime", "-sign", "-text", "-in", src, "-out", security_files(dir, "", level).governance, "-signer",
             ca.ca_certificate, "-inkey", ca.ca_key});
  }

  // Who publishes and reads what, per process.
  const DeploymentTopics topics = map_topics(d, registry);
  std::map<std::string, std::set<std::string>> publish, subscribe;
  for (const auto& [topic, producer] : topics.producer) {
    const std::string from = d.find(producer.component)->process;
    publish[from].insert("sbw_" + topic);
    if (topics.readers.count(topic))
      for (const std::string& reader : topics.readers.at(topic))
        if (d.find(reader)->process != from) subscribe[d.find(reader)->process].insert("sbw_" + topic);
  }
  const auto now = std::chrono::system_clock::now();
  const std::string not_before = iso_time(now - std::chrono::hours(24));
  const std::string not_after = iso_time(now + std::chrono::hours(24) * options.valid_days);

  SecurityInitResult result{dir, d.processes()};
  for (const std::string& process : result.processes) {
    const SecurityFiles f = security_files(dir, process);
    const std::string csr = dir + "/" + process + ".csr";
    openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", f.private_key});
    chmod(f.private_key.c_str(), 0600);
    openssl({"req", "-new", "-key", f.private_key, "-out", csr, "-subj", fmt::format("/O=sbw/CN={}", process)});
    openssl({"x509", "-req", "-in", csr, "-CA", ca.ca_certificate, "-CAkey", ca.ca_key, "-CAcreateserial", "-out",
             f.certificate, "-days", days});
    fs::remove(csr, ec);
    // The permissions' subject must be the certificate's, in RFC 2253 form.
    const CommandResult subject =
        run_command({"openssl", "x509", "-noout", "-subject", "-nameopt", "RFC2253", "-in", f.certificate});
    std::string name = subject.output.substr(0, subject.output.find('\n'));
    if (subject.exit_code != 0 || name.rfind("subject=", 0) != 0)
      throw std::runtime_error("security init: cannot read the subject of " + f.certificate + ": " + subject.output);
    name = name.substr(8);
    std::vector<std::string> pub(publish[process].begin(), publish[process].end());
    std::vector<std::string> sub(subscribe[process].begin(), subscribe[process].end());
    pub.push_back("sbw_progress");
    sub.push_back("sbw_progress");
    pub.push_back("sbw_" + steps_topic(process));  // its own step reports; any peer's may be waited for
    sub.push_back("sbw_" + steps_topic("*"));
    const std::string src = dir + "/" + process + ".permissions.xml";
    write_file(src, permissions_xml(name, pub, sub, not_before, not_after));
    openssl({"smime", "-sign", "-text", "-in", src, "-out", f.permissions, "-signer", ca.ca_certificate, "-inkey",
             ca.ca_key});
  }
  fs::remove(dir + "/ca.cert.srl", ec);
  return result;
}

}  // namespace sbw
