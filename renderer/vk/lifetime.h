// lifetime.h — who destroys what: Owned<T> for a finished object, OnFailure for one being built.
//
// The objects themselves stay plain structs with create/destroy pairs (VulkanContext, Renderer, Image, ...);
// these two wrappers only decide when the destroy function runs, so that no caller needs a try/catch
// to clean up on the way out:
//   - Owned<T> holds one created object and destroys it when it goes out of scope, on return and on an
//     exception alike. Owners declared one after another are destroyed in reverse order (a renderer
//     before the context it was created on).
//   - OnFailure runs its undo only when the scope is left by an exception: a create function builds its
//     struct member by member and, should a step throw, destroys what exists with the struct's own
//     destroy function (which therefore accepts a part-built struct: null handles are skipped).
#pragma once
#include <exception>
#include <utility>

namespace diffenv {

// Sole owner of `value`; `destroy(value)` runs in the destructor. Neither copied nor moved, so what was
// created from the object (a Renderer keeps a pointer to its VulkanContext) stays valid while it lives.
//   Owned ctx{createContext(options), destroyContext};
//   Owned renderer{createRenderer(*ctx, w, h), destroyRenderer};
template <class T, class Destroy>
class Owned {
 public:
  Owned(T value, Destroy destroy) : value_(std::move(value)), destroy_(std::move(destroy)) {}
  ~Owned() { destroy_(value_); }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;

  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }

 private:
  T value_;
  Destroy destroy_;
};

template <class T, class Destroy>
Owned(T, Destroy) -> Owned<T, Destroy>;

// Runs `undo` if the enclosing scope is left by an exception (std::experimental::scope_fail):
//   Image img;
//   OnFailure undo{[&] { destroyImage(ctx, img); }};
//   ... create the parts of img, any of which may throw ...
//   return img;  // a normal return leaves img alone
template <class F>
class OnFailure {
 public:
  explicit OnFailure(F undo) : undo_(std::move(undo)), exceptions_(std::uncaught_exceptions()) {}
  ~OnFailure() {
    if (std::uncaught_exceptions() > exceptions_) undo_();
  }
  OnFailure(const OnFailure&) = delete;
  OnFailure& operator=(const OnFailure&) = delete;

 private:
  F undo_;
  int exceptions_;
};

}  // namespace diffenv
