// gestures.h — mouse gestures on the orbit camera: orbit, pan, zoom, frame; no flip at the poles.
#pragma once
#include "renderer/core/camera.h"
#include "renderer/core/settings.h"

namespace diffenv {

// Degrees of yaw/pitch per window pixel of drag.
inline constexpr double kOrbitDegPerPixel = 0.3;

// Left drag by (dx, dy) window pixels: the model follows the cursor (dragging right turns its front to
// the right, dragging down tips its top toward the viewer). Pitch is clamped to [-90, 90] like the
// glTF Sample Viewer and Filament's orbit manipulator, so the camera never turns over at a pole.
void orbit(OrbitCamera& cam, double dx, double dy);

// Shift + left drag by dx window pixels: the environment's rotation about +Y (degrees, kept in (-180, 180]),
// at the orbit's rate. Dragging right moves the reflections and the background right, with the cursor,
// seen from the default camera (looking down -Z, where the map's u grows to the right).
double rotateEnvironment(double degrees, double dx);
void rotateEnvironment(ShadingSettings& s, double dx);  // the same, on the shading's rotation

// Right/middle drag by (dx, dy) framebuffer pixels: the point under the cursor follows it (target moves
// in the view plane). `fbHeight` is the framebuffer height in pixels.
void pan(OrbitCamera& cam, double dx, double dy, int fbWidth, int fbHeight);

// Wheel: `steps` > 0 zooms in. A framing distance (<= 0) is first made explicit.
void zoom(OrbitCamera& cam, double steps, int fbWidth, int fbHeight);

// F: look at the model's bounds centre from the framing distance, keeping the direction.
void frameModel(OrbitCamera& cam, const OrbitCamera& home);

// The distance in bounding radii that cameraMatrices uses (resolving "frame the model").
double effectiveDistance(const OrbitCamera& cam, int fbWidth, int fbHeight);

}  // namespace diffenv
