// window.h — the GLFW window and the input gathered between frames (drags, wheel, keys, drops, the pointer).
#pragma once
#include <set>
#include <string>
#include <vector>

struct GLFWwindow;

namespace diffenv {

struct KeyPress {
  int key;
  int mods;
};

// What happened since the last takeInput(). Mouse gestures and keys that Dear ImGui wants are left out.
struct WindowInput {
  double orbitDx = 0, orbitDy = 0;  // window pixels, left drag
  double rotateDx = 0;              // window pixels, Shift + left drag: the environment's rotation
  double panDx = 0, panDy = 0;      // framebuffer pixels, right or middle drag
  double scroll = 0;                // wheel steps, > 0 away from the user
  std::vector<KeyPress> keys;
  std::vector<std::string> drops;   // dropped file paths
  bool dragging = false;            // a camera button is held now
  bool hovered = false;             // the pointer is over the window now
  double cursorX = 0, cursorY = 0;  // where, in window pixels (meaningful when hovered)
  bool any() const {
    return orbitDx || orbitDy || rotateDx || panDx || panDy || scroll || !keys.empty() || !drops.empty();
  }
};

struct Window {
  GLFWwindow* handle = nullptr;
  WindowInput input;
  int dragButton = -1;          // GLFW mouse button driving a camera gesture, -1: none
  bool dragRotatesEnv = false;  // the left drag began with Shift held: it turns the environment
  double lastX = 0, lastY = 0;
  int windowedX = 0, windowedY = 0, windowedW = 0, windowedH = 0;  // to leave fullscreen
  double lastEvent = 0.0;  // glfwGetTime() of the last input event (ImGui's included)
  struct HeldKey {
    int key, scancode, mods;
  };
  std::vector<HeldKey> heldReleases;  // key releases ImGui has not seen the press of yet
  std::set<int> pressedThisFrame;
  // The panel's rectangle in the last frame drawn (window coordinates; empty when hidden). ImGui's
  // WantCaptureMouse is as old as the last NewFrame: a cursor that moved onto the panel and scrolled
  // within one slow frame would still zoom the view, so events also test the cursor against this.
  float panelMin[2] = {0, 0}, panelMax[2] = {0, 0};
};

// "": GLFW started. Otherwise a reason (no display, no Vulkan loader) without side effects on stderr.
std::string initGlfw();
void terminateGlfw();
// Vulkan instance extensions GLFW needs for surfaces.
std::vector<const char*> requiredInstanceExtensions();

// Creates the window (no GL context) and installs the input callbacks, which also feed ImGui's GLFW
// backend (initialise it with install_callbacks = false). Throws std::runtime_error on failure.
void createWindow(Window& w, int width, int height, const std::string& title);
void destroyWindow(Window& w);

// Before polling events: hands ImGui the key releases held back since the last frame.
void releaseHeldKeys(Window& w);
WindowInput takeInput(Window& w);
void framebufferSize(const Window& w, int& width, int& height);
bool iconified(const Window& w);  // minimised or not mapped: nothing to draw
void toggleFullscreen(Window& w);
void setTitle(Window& w, const std::string& title);
bool shouldClose(const Window& w);
void requestClose(Window& w);
double timeNow();  // glfwGetTime()

}  // namespace diffenv
