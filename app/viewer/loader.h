// loader.h — opening models and environments on a worker thread, so the window stays responsive.
#pragma once
#include <functional>
#include <future>
#include <optional>
#include <string>

#include "renderer/core/scene.h"
#include "renderer/io/environment.h"

namespace diffenv {

// One load at a time per kind; a request made while one runs waits for it (queued, last one wins).
template <class T>
struct AsyncLoad {
  std::future<T> running;
  std::string runningName;
  std::string queued;  // next request, "" = none
};

struct Loaders {
  AsyncLoad<Scene> model;
  AsyncLoad<Environment> env;
  SceneContent content;        // what model loads read beyond geometry and roughness (normal maps, base colour)
  std::function<void()> wake;  // called on the worker thread when a load ends (the viewer's event wait)
};

// What a finished load gave: a value or a one-line error, and the name it was asked with.
template <class T>
struct Loaded {
  std::string name;
  std::optional<T> value;
  std::string error;
};

void requestModel(Loaders& l, const std::string& path);        // "sphere" or a .gltf/.glb, with l.content
void requestEnvironment(Loaders& l, const std::string& name);  // file, installed name, "builtin"
// Non-blocking: a finished load, if any (and starts the queued one).
std::optional<Loaded<Scene>> takeModel(Loaders& l);
std::optional<Loaded<Environment>> takeEnvironment(Loaders& l);
bool busy(const Loaders& l, bool model);
// Which kind a dropped file is: "model" (.gltf/.glb) or "env" (anything else).
std::string kindOfPath(const std::string& path);
// Blocks until the workers are done (shutdown).
void waitLoaders(Loaders& l);

}  // namespace diffenv
