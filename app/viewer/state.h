// state.h — what the panel shows besides the settings, and what it asks the main loop to do.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "app/viewer/budget.h"

namespace diffenv {

struct ViewerStatus {
  std::string modelName, envName;    // shown now
  std::string modelError, envError;  // the last failed open (one line), cleared by a good one
  bool loadingModel = false, loadingEnv = false;
  std::string shaderDir;      // "" = hot reload off
  std::string shaderMessage;  // last reload result
  bool shaderFailed = false;
  std::string screenshotMessage;
  bool screenshotFailed = false;
  std::string cameraMessage;  // the last camera or bookmark key (app/viewer/cameras.h)
  std::string settingsPath;  // "" = not persisted
  uint32_t accumulated = 0;  // frames in the running mean
  uint32_t frameLimit = 0;   // accumulation stops here
  bool converged = false;    // the still view has converged (app/viewer/converge.h): the window rests
  std::string convergence;   // "converged after N frames (S spp) in X s" or the running estimate
  uint32_t targetWidth = 0, targetHeight = 0;
  bool preview = false;        // rendering at the preview scale now
  std::vector<float> frameMs;  // recent loop times of rendered frames, oldest first
  float gpuMs = 0.0f;          // GPU time of the last rendered frame (0: unknown)
  std::string device, presentMode;
  RenderChoice choice;       // what the frame budget chose for the last frame
  float predictedMs = 0.0f;  // its predicted interval (< 0: nothing measured yet)
};

struct UiRequests {
  std::string openModel, openEnv;  // non-empty: open this
  bool screenshotPng = false, screenshotExr = false;
  bool frameModel = false, resetCamera = false;
  float panelMin[2] = {0, 0}, panelMax[2] = {0, 0};  // the panel's rectangle this frame, window coordinates
};

// The panel's text fields, kept between frames.
struct UiText {
  std::string modelPath, envPath;
};

}  // namespace diffenv
