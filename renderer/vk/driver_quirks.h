// driver_quirks.h — process-wide settings a Vulkan driver reads once, before the first instance exists.
#pragma once
#include <string>

namespace diffenv {

// Mesa's llvmpipe/lavapipe (gallivm) may give one texture LOD to each 2x2 pixel quad of a fragment
// shader instead of one per pixel (its "quad LOD" optimisation). diffenv's filtered estimator gives every
// sample its own explicit LOD, so when GALLIVM_PERF is not set this sets GALLIVM_PERF=no_quad_lod (per-
// pixel LODs). A GALLIVM_PERF the user set is kept as it is. No effect on other drivers, which do not
// read the variable. Idempotent and thread-safe; call before vkCreateInstance (gallivm reads the
// variable once per process). See docs/numerics.md, "2x2-quad LOD".
void applyDriverQuirks();

// What applyDriverQuirks found and did, one line (e.g. "GALLIVM_PERF=no_quad_lod (set by diffenv)").
std::string driverQuirksSummary();

}  // namespace diffenv
