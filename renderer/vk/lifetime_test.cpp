// lifetime_test.cpp — Owned destroys in reverse order on return and on an exception; OnFailure undoes only on one.
#include "renderer/vk/lifetime.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace diffenv {
namespace {

struct Log {
  std::string events;
};

void buildTwo(Log& log, bool fail) {
  Owned a{'a', [&log](char& c) { log.events += std::string("~") + c; }};
  Owned b{'b', [&log](char& c) { log.events += std::string("~") + c; }};
  log.events += "built ";
  if (fail) throw std::runtime_error("step failed");
}

TEST(Lifetime, OwnedDestroysInReverseOrderOnEveryExit) {
  Log ok;
  buildTwo(ok, false);
  EXPECT_EQ(ok.events, "built ~b~a");
  Log failed;
  EXPECT_THROW(buildTwo(failed, true), std::runtime_error);
  EXPECT_EQ(failed.events, "built ~b~a");
}

int createPart(Log& log, bool fail) {
  int part = 0;
  OnFailure undo{[&] { log.events += "undo(" + std::to_string(part) + ")"; }};
  part = 1;  // the first half exists
  if (fail) throw std::runtime_error("second half failed");
  part = 2;
  return part;
}

TEST(Lifetime, OnFailureUndoesOnlyOnAnException) {
  Log ok;
  EXPECT_EQ(createPart(ok, false), 2);
  EXPECT_EQ(ok.events, "");
  Log failed;
  EXPECT_THROW(createPart(failed, true), std::runtime_error);
  EXPECT_EQ(failed.events, "undo(1)");
}

// A create function that succeeds while another exception unwinds (a destructor building something)
// keeps what it built: OnFailure counts the exceptions in flight when it was made.
TEST(Lifetime, OnFailureIgnoresExceptionsAlreadyInFlight) {
  Log log;
  struct BuildsWhileUnwinding {
    Log& log;
    ~BuildsWhileUnwinding() { createPart(log, false); }
  };
  try {
    BuildsWhileUnwinding b{log};
    throw std::runtime_error("outer");
  } catch (const std::runtime_error&) {}
  EXPECT_EQ(log.events, "");
}

}  // namespace
}  // namespace diffenv
