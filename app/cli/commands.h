// commands.h — one function per subcommand; each returns the process exit code or throws InputError/VulkanError.
#pragma once
#include <optional>
#include <string>

#include "app/cli/scene_options.h"

namespace diffenv {

struct RenderOptions {
  SceneOptions scene;
  std::string output;
  std::string settingsFile;           // --settings: a screenshot's recipe or the viewer's settings file
  std::optional<OrbitCamera> camera;  // the recipe's exact camera (else the scene flags' camera)
  uint32_t frames = 1;
  bool time = false;
  int device = -1;
  bool exrFloat = false;
  uint32_t turntable = 0;  // --turntable N: N frames of one 360-degree orbit, -o a frame pattern
  std::string video;       // --video FILE (with --turntable): the frames through ffmpeg too
  double fps = 30.0;       // --fps: the video's frame rate
  uint32_t scale = 1;      // --scale K: K times the size (the recipe's or --size) per side, the same framing
};

struct ReferenceCommandOptions {
  SceneOptions scene;
  std::string output;
  int threads = 0;
  double density = 2.0;
  int subPixelBits = 8;  // the rasteriser's sub-pixel grid to mirror (lavapipe's)
  bool exrFloat = false;
};

struct CompareOptions {
  std::string a, b;
  ViewerSettings settings;                 // --exposure, --tonemap: the display the PSNR is measured through
  std::optional<double> minPsnr, maxRmse;  // golden-image thresholds: exit 1 with a FAIL: line when missed
  std::string diff;                        // a false-colour PNG of the per-pixel error, with its scale
  double diffScale = 0.0;                  // the colour bar's top; 0: the largest error
};

int runRender(const RenderOptions& o);
int runReference(const ReferenceCommandOptions& o);
int runCompare(const CompareOptions& o);
int runDevices();

// True when DIFFENV_VALIDATION is set to anything but 0: enable the Khronos validation layer.
bool validationRequested();
// Checks an output path before any work: supported extension, existing folder. Throws InputError.
void checkOutputPath(const std::string& path, bool allowPng = true);

}  // namespace diffenv
