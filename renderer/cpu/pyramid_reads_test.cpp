// pyramid_reads_test.cpp — which estimator restarts its mean for which kind of level change (a table of cases).
#include "renderer/cpu/pyramid_reads.h"

#include <gtest/gtest.h>

namespace diffenv {
namespace {

// The level changes the viewer sees after a load: the scene's own level arriving, a level of every t's
// range arriving between the shown t's neighbours or away from them, and the atlas repacked (same levels).
enum class Change { OwnLevel, RangeBetween, RangeElsewhere, Repacked };

struct Tables {
  std::vector<double> before, after;
};

// Shown: t = 0.36 (and a texture's range [0.4, 0.6] where it applies). Resident before: 0.2, 0.5, 0.9
// (the range's levels so far); the change adds or moves one level.
Tables tablesFor(Change c) {
  const std::vector<double> base = {0.2, 0.5, 0.9};
  switch (c) {
    case Change::OwnLevel: return {base, {0.2, 0.36, 0.5, 0.9}};
    case Change::RangeBetween: return {base, {0.2, 0.3, 0.5, 0.9}};    // between 0.2 and 0.36's upper 0.5
    case Change::RangeElsewhere: return {base, {0.2, 0.5, 0.7, 0.9}};  // above 0.36's pair
    case Change::Repacked: return {base, {0.9, 0.5, 0.2}};             // same levels, new places
  }
  return {};
}

PyramidNeeds uniformT() {
  PyramidNeeds n;
  n.values = {0.36};
  return n;
}

struct Case {
  const char* what;
  uint32_t view, method;
  bool split;
  uint32_t splitMethod;
  Change change;
  bool restarts;
};

TEST(PyramidReads, RestartsOnlyWhenAnEstimatorOnScreenReadsTheChangedLevels) {
  const Case cases[] = {
      // The sampling estimators read the environment's mips only: no level change restarts them.
      {"paper, own level", DE_VIEW_SHADED, DE_METHOD_PAPER, false, 0, Change::OwnLevel, false},
      {"paper, range between", DE_VIEW_SHADED, DE_METHOD_PAPER, false, 0, Change::RangeBetween, false},
      {"paper, range elsewhere", DE_VIEW_SHADED, DE_METHOD_PAPER, false, 0, Change::RangeElsewhere, false},
      {"stratified, own level", DE_VIEW_SHADED, DE_METHOD_STRATIFIED, false, 0, Change::OwnLevel, false},
      {"stratified, range between", DE_VIEW_SHADED, DE_METHOD_STRATIFIED, false, 0, Change::RangeBetween, false},
      {"filtered, own level", DE_VIEW_SHADED, DE_METHOD_FILTERED, false, 0, Change::OwnLevel, false},
      {"filtered, range between", DE_VIEW_SHADED, DE_METHOD_FILTERED, false, 0, Change::RangeBetween, false},
      // Prefiltered drawn with neighbouring levels (0.2 and 0.5 around 0.36): a level that changes its pair
      // restarts it; its own level too (then it is exact).
      {"prefiltered, own level", DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, Change::OwnLevel, true},
      {"prefiltered, range between", DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, Change::RangeBetween, true},
      {"prefiltered, range elsewhere", DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, Change::RangeElsewhere, false},
      {"prefiltered, repacked", DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, Change::Repacked, false},
      {"corrected frames, range between", DE_VIEW_SHADED, DE_METHOD_PREFILTERED_CORRECTED, false, 0,
       Change::RangeBetween, true},
      // A debug view runs no estimator.
      {"debug view, prefiltered, own level", DE_VIEW_SHADED + 1, DE_METHOD_PREFILTERED, false, 0, Change::OwnLevel,
       false},
      // A split view's right side counts as much as its left.
      {"split paper | prefiltered, range between", DE_VIEW_SHADED, DE_METHOD_PAPER, true, DE_METHOD_PREFILTERED,
       Change::RangeBetween, true},
      {"split paper | filtered, range between", DE_VIEW_SHADED, DE_METHOD_PAPER, true, DE_METHOD_FILTERED,
       Change::RangeBetween, false},
  };
  for (const Case& c : cases) {
    PyramidReaders shown{c.view, c.method, c.split, c.splitMethod, uniformT()};
    const Tables t = tablesFor(c.change);
    EXPECT_EQ(pyramidChangeRestartsMean(shown, t.before, t.after), c.restarts) << c.what;
  }
}

// The rule the renderer asks before it computes what the shading needs (updateFrameParams): a split view's
// method counts only when the view is split, and no debug view reads the pyramid.
TEST(PyramidReads, TheRendererAsksTheSameRuleBeforeComputingNeeds) {
  EXPECT_TRUE(pyramidReadBy(PyramidReaders{DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, {}}));
  EXPECT_FALSE(pyramidReadBy(PyramidReaders{DE_VIEW_SHADED, DE_METHOD_PAPER, false, DE_METHOD_PREFILTERED, {}}))
      << "a split method left from an earlier split is not on screen";
  EXPECT_TRUE(pyramidReadBy(PyramidReaders{DE_VIEW_SHADED, DE_METHOD_PAPER, true, DE_METHOD_PREFILTERED, {}}));
  EXPECT_FALSE(
      pyramidReadBy(PyramidReaders{DE_VIEW_SHADED + 1, DE_METHOD_PREFILTERED, true, DE_METHOD_PREFILTERED, {}}));
  const PyramidReaders filtered{DE_VIEW_SHADED, DE_METHOD_FILTERED, false, 0, uniformT()};
  EXPECT_TRUE(pyramidReads(filtered).values.empty()) << "needs not read are not reported";
}

TEST(PyramidReads, AnExactLevelIgnoresLevelsAddedBesideIt) {
  // Prefiltered with its own level resident (exact): the pair's upper level has weight 0, so a level
  // arriving between it and its upper neighbour changes nothing; the mirror (t = 0) reads level 0 alone.
  PyramidReaders shown{DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, uniformT()};
  EXPECT_FALSE(pyramidChangeRestartsMean(shown, {0.2, 0.36, 0.5}, {0.2, 0.36, 0.4, 0.5}));
  EXPECT_FALSE(pyramidChangeRestartsMean(shown, {0.2, 0.36, 0.5}, {0.1, 0.2, 0.36, 0.5}));
  // ... but its own level leaving (evicted) does.
  EXPECT_TRUE(pyramidChangeRestartsMean(shown, {0.2, 0.36, 0.5}, {0.2, 0.5}));
  PyramidReaders mirror{DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, PyramidNeeds{}};
  EXPECT_FALSE(pyramidChangeRestartsMean(mirror, {}, {0.5}));
  // No level above t yet (prefiltered draws filtered): the first one above makes the pair, and restarts.
  EXPECT_TRUE(pyramidChangeRestartsMean(shown, {0.2}, {0.2, 0.9}));
}

TEST(PyramidReads, BlurredBackgroundReadsItsTWithTheModelsEstimator) {
  // --background-roughness 0.7 beside the model's 0.36: T is among the needs (pyramidNeeds); prefiltered
  // reads its pair (or its own level: the one-lookup variant), paper samples the environment.
  PyramidNeeds n;
  n.values = {0.36, 0.7};
  PyramidReaders pre{DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, n};
  PyramidReaders paper{DE_VIEW_SHADED, DE_METHOD_PAPER, false, 0, n};
  const std::vector<double> before = {0.36, 0.5, 0.9};
  EXPECT_TRUE(pyramidChangeRestartsMean(pre, before, {0.36, 0.5, 0.6, 0.9}));   // T's pair 0.5..0.9 split
  EXPECT_TRUE(pyramidChangeRestartsMean(pre, before, {0.36, 0.5, 0.7, 0.9}));   // T's own level: one lookup
  EXPECT_FALSE(pyramidChangeRestartsMean(pre, {0.36, 0.7}, {0.36, 0.5, 0.7}));  // both exact
  EXPECT_FALSE(pyramidChangeRestartsMean(paper, before, {0.36, 0.5, 0.7, 0.9}));
}

TEST(PyramidReads, ATexturesRangeReadsEveryLevelOverIt) {
  // A roughness texture over [0.4, 0.6]: its texels interpolate between whichever levels lie around them,
  // so even with its own levels resident a range level inside [0.4, 0.6] changes the image; one outside
  // does not.
  PyramidNeeds n;
  n.textured.lo = 0.4;
  n.textured.hi = 0.6;
  n.textured.values = {{0.4, 0.5}, {0.6, 0.5}};
  PyramidReaders pre{DE_VIEW_SHADED, DE_METHOD_PREFILTERED, false, 0, n};
  EXPECT_TRUE(pyramidChangeRestartsMean(pre, {0.4, 0.6}, {0.4, 0.5, 0.6}));
  EXPECT_FALSE(pyramidChangeRestartsMean(pre, {0.4, 0.6}, {0.2, 0.4, 0.6, 0.9}));
  EXPECT_FALSE(pyramidChangeRestartsMean(pre, {0.4, 0.6}, {0.6, 0.4}));
  PyramidReaders filtered{DE_VIEW_SHADED, DE_METHOD_FILTERED, false, 0, n};
  EXPECT_FALSE(pyramidChangeRestartsMean(filtered, {0.4, 0.6}, {0.4, 0.5, 0.6}));
}

}  // namespace
}  // namespace diffenv
