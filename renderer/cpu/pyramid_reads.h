// pyramid_reads.h — which pyramid levels the frames on screen read, and whether a change of the resident levels restarts their running mean.
#pragma once
#include <cstdint>
#include <vector>

#include "renderer/cpu/pyramid.h"

namespace diffenv {

// What the frames being accumulated show, as far as the pyramid goes: the view (a debug view runs no
// estimator), the estimator asked for the model's pixels (and a blurred background, which is shaded by the
// same estimator: kernel.glsl shadeBackground), a split view's right side, and the t the shading shows
// (pyramidNeeds: the model's roughness values, a texture's distribution, the blurred background's T).
struct PyramidReaders {
  uint32_t view = 0;    // DE_VIEW_*
  uint32_t method = 0;  // DE_METHOD_* asked for (prefiltered counts while it still draws filtered)
  bool split = false;
  uint32_t splitMethod = 0;
  PyramidNeeds needs;
};

// Whether an estimator on screen reads the pyramid: prefiltered's lookup pair and its corrected frames, in
// a shaded view (paper, stratified and filtered read the environment's mips only, at t = 0 too; so do the
// sharp background and the debug views). The one rule: the renderer also asks it before computing `needs`.
bool pyramidReadBy(uint32_t view, uint32_t method);
bool pyramidReadBy(const PyramidReaders& shown);  // the model's estimator or a split view's right side

// The levels those frames read: `needs` when pyramidReadBy(shown), else nothing.
PyramidNeeds pyramidReads(const PyramidReaders& shown);

// Whether the resident levels going from `before` to `after` (the t of the levels in the shader's table,
// level 0 excluded, any order) change what frames reading `reads` show: a t read is a bracket lookup
// (kernel.glsl pyramidBracket): its own level alone when resident (weight 0 for the next), else the pair
// around it; a texture's distribution reads every level over its range. A level added elsewhere, or the
// same levels moved in the atlas, changes nothing read.
bool pyramidChangeAltersReads(const std::vector<double>& before, const std::vector<double>& after,
                              const PyramidNeeds& reads);

// The decision the renderer takes whenever the level table changes: restart the running mean only when a
// level read by what is shown came, went or now brackets a t differently.
bool pyramidChangeRestartsMean(const PyramidReaders& shown, const std::vector<double>& before,
                               const std::vector<double>& after);

}  // namespace diffenv
