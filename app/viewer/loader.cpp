// loader.cpp — std::async around loadSceneOption / loadEnvironmentOption, errors as one line.
#include "app/viewer/loader.h"

#include <chrono>
#include <filesystem>

#include "app/cli/scene_options.h"
#include "renderer/core/result.h"
#include "renderer/core/strings.h"

namespace diffenv {

namespace {

template <class T, class F>
void start(AsyncLoad<T>& a, const std::string& name, F load, const std::function<void()>& wake) {
  if (a.running.valid()) {
    a.queued = name;
    return;
  }
  a.runningName = name;
  a.running = std::async(std::launch::async, [name, load, wake] {
    struct WakeOnExit {
      const std::function<void()>& f;
      ~WakeOnExit() {
        if (f) f();
      }
    } onExit{wake};
    return load(name);
  });
}

template <class T, class F>
std::optional<Loaded<T>> take(AsyncLoad<T>& a, F load, const std::function<void()>& wake) {
  if (!a.running.valid() || a.running.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return std::nullopt;
  Loaded<T> out;
  out.name = a.runningName;
  try {
    out.value.emplace(a.running.get());
  } catch (const InputError& e) { out.error = e.message; } catch (const std::exception& e) {
    out.error = out.name + ": " + e.what();
  }
  a.running = {};
  if (!a.queued.empty()) {
    std::string next = a.queued;
    a.queued.clear();
    start(a, next, load, wake);
  }
  return out;
}

auto modelLoader(SceneContent content) {
  return [content](const std::string& p) { return loadSceneOption(p, content); };
}
Environment loadEnv(const std::string& e) { return loadEnvironmentOption(e); }

}  // namespace

void requestModel(Loaders& l, const std::string& path) { start(l.model, path, modelLoader(l.content), l.wake); }
void requestEnvironment(Loaders& l, const std::string& name) { start(l.env, name, loadEnv, l.wake); }
std::optional<Loaded<Scene>> takeModel(Loaders& l) { return take(l.model, modelLoader(l.content), l.wake); }
std::optional<Loaded<Environment>> takeEnvironment(Loaders& l) { return take(l.env, loadEnv, l.wake); }

bool busy(const Loaders& l, bool model) { return model ? l.model.running.valid() : l.env.running.valid(); }

std::string kindOfPath(const std::string& path) {
  const std::string e = lowerExtension(path);
  // Everything else goes to the environment loader, which reads any image OIIO reads and says why not.
  return e == ".gltf" || e == ".glb" ? "model" : "env";
}

void waitLoaders(Loaders& l) {
  if (l.model.running.valid()) l.model.running.wait();
  if (l.env.running.valid()) l.env.running.wait();
  l.model.queued.clear();
  l.env.queued.clear();
}

}  // namespace diffenv
