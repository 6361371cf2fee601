// libFuzzer target of the deployment loader (scripts/fuzz.sh): any bytes,
// parsed as a deployment file. A ConfigError is the expected answer to bad
// input; anything else - another exception, a crash, a sanitizer report, a
// hang, more memory than the limit - is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "builtin/builtin.h"
#include "runtime/config.h"
#include "deployment/deployment.h"
#include "runtime/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    sbw::parse_deployment(text, "fuzz.yaml", sbw::builtin_components(), {});
  } catch (const sbw::ConfigError&) {
  }
  return 0;
}
