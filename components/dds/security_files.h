#pragma once
// Where the DDS Security files of a deployment live (docs/security.md): the
// layout `sbw security init` writes and the DDS transport reads. One CA signs
// the identities and the access-control documents.

#include <string>

namespace sbw {

struct SecurityFiles {
  std::string ca_certificate;  // identity CA and permissions CA
  std::string ca_key;          // kept beside it: `sbw security init` signs with it
  std::string governance;      // signed (S/MIME) governance document of the protection level
  std::string certificate;     // this process's identity
  std::string private_key;
  std::string permissions;  // signed permissions of this process
};

// `protection`: encrypt | sign | none (dds.security.protection); init signs one
// governance document per level, so the level can change without a new init.
inline SecurityFiles security_files(const std::string& directory, const std::string& process,
                                    const std::string& protection = "encrypt") {
  const std::string d = directory + "/";
  return {d + "ca.cert.pem",         d + "ca.key.pem",         d + "governance-" + protection + ".p7s",
          d + process + ".cert.pem", d + process + ".key.pem", d + process + ".permissions.p7s"};
}

}  // namespace sbw
