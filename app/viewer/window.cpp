// window.cpp — GLFW setup and callbacks; ImGui's capture flags decide who gets each event.
#include "app/viewer/window.h"

#include <cstdlib>
#include <stdexcept>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

namespace diffenv {

namespace {

std::string g_lastGlfwError;

void onGlfwError(int, const char* message) { g_lastGlfwError = message ? message : "unknown GLFW error"; }

Window& self(GLFWwindow* h) { return *static_cast<Window*>(glfwGetWindowUserPointer(h)); }

// ImGui's GLFW backend is initialised without its own callbacks; these forward to it.
bool imguiReady() { return ImGui::GetCurrentContext() && ImGui::GetIO().BackendPlatformUserData; }
bool imguiWantsMouse() { return imguiReady() && ImGui::GetIO().WantCaptureMouse; }
// ImGui wants the mouse, or the cursor is over the panel right now (see Window::panelMin).
bool uiHasMouse(GLFWwindow* h) {
  if (imguiWantsMouse()) return true;
  const Window& w = self(h);
  double x, y;
  glfwGetCursorPos(h, &x, &y);
  return x >= w.panelMin[0] && x < w.panelMax[0] && y >= w.panelMin[1] && y < w.panelMax[1];
}
bool imguiWantsKeyboard() { return imguiReady() && ImGui::GetIO().WantCaptureKeyboard; }

void onFocus(GLFWwindow* h, int focused) {
  if (imguiReady()) ImGui_ImplGlfw_WindowFocusCallback(h, focused);
}

void onCursorEnter(GLFWwindow* h, int entered) {
  if (imguiReady()) ImGui_ImplGlfw_CursorEnterCallback(h, entered);
}

void onMouseButton(GLFWwindow* h, int button, int action, int mods) {
  Window& w = self(h);
  w.lastEvent = glfwGetTime();
  if (imguiReady()) ImGui_ImplGlfw_MouseButtonCallback(h, button, action, mods);
  if (action == GLFW_PRESS && w.dragButton < 0 && button <= GLFW_MOUSE_BUTTON_MIDDLE && !uiHasMouse(h)) {
    w.dragButton = button;
    w.dragRotatesEnv = button == GLFW_MOUSE_BUTTON_LEFT && (mods & GLFW_MOD_SHIFT) != 0;
    glfwGetCursorPos(h, &w.lastX, &w.lastY);
  } else if (action == GLFW_RELEASE && button == w.dragButton) {
    w.dragButton = -1;
  }
}

void onCursor(GLFWwindow* h, double x, double y) {
  Window& w = self(h);
  w.lastEvent = glfwGetTime();
  if (w.dragButton < 0) return;
  double dx = x - w.lastX, dy = y - w.lastY;
  w.lastX = x;
  w.lastY = y;
  if (w.dragButton == GLFW_MOUSE_BUTTON_LEFT && w.dragRotatesEnv) {
    w.input.rotateDx += dx;
  } else if (w.dragButton == GLFW_MOUSE_BUTTON_LEFT) {
    w.input.orbitDx += dx;
    w.input.orbitDy += dy;
  } else {
    int ww, wh, fw, fh;
    glfwGetWindowSize(h, &ww, &wh);
    glfwGetFramebufferSize(h, &fw, &fh);
    w.input.panDx += ww > 0 ? dx * fw / ww : dx;
    w.input.panDy += wh > 0 ? dy * fh / wh : dy;
  }
}

void onScroll(GLFWwindow* h, double dx, double dy) {
  self(h).lastEvent = glfwGetTime();
  if (!uiHasMouse(h)) self(h).input.scroll += dy;
  if (imguiReady()) ImGui_ImplGlfw_ScrollCallback(h, dx, dy);
}

// ImGui 1.86 samples key state once per frame, so a press and release inside one slow frame (common
// at 5 fps on a software rasteriser, and always with xdotool) would be lost: such a release is held
// back until the next frame has seen the key down.
void onKey(GLFWwindow* h, int key, int scancode, int action, int mods) {
  Window& w = self(h);
  w.lastEvent = glfwGetTime();
  if (action == GLFW_PRESS && !imguiWantsKeyboard()) w.input.keys.push_back({key, mods});
  if (!imguiReady()) return;
  if (action == GLFW_RELEASE && w.pressedThisFrame.count(key)) {
    w.heldReleases.push_back({key, scancode, mods});
    return;
  }
  if (action == GLFW_PRESS) w.pressedThisFrame.insert(key);
  ImGui_ImplGlfw_KeyCallback(h, key, scancode, action, mods);
}

void onChar(GLFWwindow* h, unsigned int c) {
  self(h).lastEvent = glfwGetTime();
  if (imguiReady()) ImGui_ImplGlfw_CharCallback(h, c);
}

void onDrop(GLFWwindow* h, int count, const char** paths) {
  self(h).lastEvent = glfwGetTime();
  for (int i = 0; i < count; ++i)
    if (paths[i]) self(h).input.drops.emplace_back(paths[i]);
}

}  // namespace

std::string initGlfw() {
  glfwSetErrorCallback(onGlfwError);
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland)) return "no $DISPLAY";
  if (!glfwInit()) return g_lastGlfwError.empty() ? "glfwInit failed" : g_lastGlfwError;
  if (!glfwVulkanSupported()) {
    glfwTerminate();
    return "GLFW found no Vulkan loader";
  }
  return {};
}

void terminateGlfw() { glfwTerminate(); }

std::vector<const char*> requiredInstanceExtensions() {
  uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  return std::vector<const char*>(names, names + (names ? n : 0));
}

void createWindow(Window& w, int width, int height, const std::string& title) {
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  w.handle = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w.handle) throw std::runtime_error("cannot create the window: " + g_lastGlfwError);
  glfwSetWindowUserPointer(w.handle, &w);
  glfwSetWindowFocusCallback(w.handle, onFocus);
  glfwSetCursorEnterCallback(w.handle, onCursorEnter);
  glfwSetMouseButtonCallback(w.handle, onMouseButton);
  glfwSetCursorPosCallback(w.handle, onCursor);
  glfwSetScrollCallback(w.handle, onScroll);
  glfwSetKeyCallback(w.handle, onKey);
  glfwSetCharCallback(w.handle, onChar);
  glfwSetDropCallback(w.handle, onDrop);
}

void destroyWindow(Window& w) {
  if (w.handle) glfwDestroyWindow(w.handle);
  w.handle = nullptr;
}

void releaseHeldKeys(Window& w) {
  for (const Window::HeldKey& k : w.heldReleases)
    if (imguiReady()) ImGui_ImplGlfw_KeyCallback(w.handle, k.key, k.scancode, GLFW_RELEASE, k.mods);
  w.heldReleases.clear();
  w.pressedThisFrame.clear();
}

WindowInput takeInput(Window& w) {
  WindowInput in = std::move(w.input);
  w.input = WindowInput{};
  in.dragging = w.dragButton >= 0;
  in.hovered = glfwGetWindowAttrib(w.handle, GLFW_HOVERED) != 0;
  glfwGetCursorPos(w.handle, &in.cursorX, &in.cursorY);
  return in;
}

void framebufferSize(const Window& w, int& width, int& height) { glfwGetFramebufferSize(w.handle, &width, &height); }

bool iconified(const Window& w) {
  // X11 without a window manager has no iconic state: an unmapped window counts as minimised too.
  return glfwGetWindowAttrib(w.handle, GLFW_ICONIFIED) != 0 || glfwGetWindowAttrib(w.handle, GLFW_VISIBLE) == 0;
}

void toggleFullscreen(Window& w) {
  if (glfwGetWindowMonitor(w.handle)) {
    glfwSetWindowMonitor(w.handle, nullptr, w.windowedX, w.windowedY, w.windowedW, w.windowedH, GLFW_DONT_CARE);
    return;
  }
  GLFWmonitor* monitor = glfwGetPrimaryMonitor();
  const GLFWvidmode* mode = monitor ? glfwGetVideoMode(monitor) : nullptr;
  if (!mode) return;
  glfwGetWindowPos(w.handle, &w.windowedX, &w.windowedY);
  glfwGetWindowSize(w.handle, &w.windowedW, &w.windowedH);
  glfwSetWindowMonitor(w.handle, monitor, 0, 0, mode->width, mode->height, mode->refreshRate);
}

void setTitle(Window& w, const std::string& title) { glfwSetWindowTitle(w.handle, title.c_str()); }

bool shouldClose(const Window& w) { return glfwWindowShouldClose(w.handle) != 0; }

void requestClose(Window& w) { glfwSetWindowShouldClose(w.handle, GLFW_TRUE); }

double timeNow() { return glfwGetTime(); }

}  // namespace diffenv
