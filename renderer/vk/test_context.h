// test_context.h — for tests: the context options CTest asks for (the validation layer with DIFFENV_VALIDATION=1).
#pragma once
#include <cstdlib>
#include <string>

#include "renderer/vk/context.h"

namespace diffenv {

// The default device; the validation layer on when DIFFENV_VALIDATION is set and not "0" (then a test
// compares validationMessageCount() before and after its work).
inline ContextOptions testContextOptions() {
  ContextOptions o;
  const char* v = std::getenv("DIFFENV_VALIDATION");
  o.validation = v && *v && std::string(v) != "0";
  return o;
}

}  // namespace diffenv
