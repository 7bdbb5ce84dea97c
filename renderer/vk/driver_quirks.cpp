// driver_quirks.cpp — GALLIVM_PERF=no_quad_lod for lavapipe unless the user chose GALLIVM_PERF.
#include "renderer/vk/driver_quirks.h"

#include <cstdlib>
#include <mutex>

namespace diffenv {

namespace {
std::once_flag g_once;
std::string g_summary;
}  // namespace

void applyDriverQuirks() {
  std::call_once(g_once, [] {
    const char* perf = std::getenv("GALLIVM_PERF");
    if (perf) {
      g_summary = std::string("GALLIVM_PERF=") + perf + " (set by the user, kept)";
      return;
    }
    // setenv, not putenv: the string is copied. overwrite = 0 keeps a value set meanwhile.
    setenv("GALLIVM_PERF", "no_quad_lod", 0);
    g_summary = "GALLIVM_PERF=no_quad_lod (set by diffenv)";
  });
}

std::string driverQuirksSummary() {
  applyDriverQuirks();
  return g_summary;
}

}  // namespace diffenv
