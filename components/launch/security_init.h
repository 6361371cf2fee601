#pragma once
// `sbw security init`: the DDS Security files of a deployment (docs/security.md).
// A development CA, one identity (EC P-256 key and certificate) per process,
// a governance document per protection level (authentication required,
// access control on every topic; data, submessages and discovery encrypted,
// signed or not protected: dds.security.protection picks one at run time) and
// one permissions document
// per process granting exactly what the deployment's wiring needs: publish the
// topics its components produce, subscribe to the ones they read from other
// processes, and the run-control topic. Documents are S/MIME-signed by the CA.
// Uses the `openssl` program (Debian `openssl`).

#include <string>
#include <vector>

#include "deployment/deployment.h"
#include "runtime/registry.h"

namespace sbw {

struct SecurityInitOptions {
  bool force = false;  // replace existing files (a new CA: every host needs the new copy)
  int valid_days = 3650;
};

struct SecurityInitResult {
  std::string directory;
  std::vector<std::string> processes;
};

// Writes into d.dds.security.resolved_directory. Throws std::runtime_error
// with the failing openssl step and its output, or if files exist and not
// `force`.
SecurityInitResult init_security(const Deployment& d, const ComponentRegistry& registry,
                                 const SecurityInitOptions& options);

// The permissions XML of one process (unsigned): exposed for tests.
std::string permissions_xml(const std::string& subject, const std::vector<std::string>& publish,
                            const std::vector<std::string>& subscribe, const std::string& not_before,
                            const std::string& not_after);

}  // namespace sbw
