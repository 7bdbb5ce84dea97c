// result.h — Result<T>: a value or a one-line error message, returned by every loader.
#pragma once
#include <optional>
#include <string>
#include <utility>

namespace diffenv {

template <class T>
class [[nodiscard]] Result {
 public:
  static Result ok(T value) {
    Result r;
    r.value_.emplace(std::move(value));
    return r;
  }
  static Result fail(std::string message) {
    Result r;
    r.error_ = std::move(message);
    return r;
  }
  explicit operator bool() const { return value_.has_value(); }
  T& operator*() { return *value_; }
  const T& operator*() const { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T take() { return std::move(*value_); }
  const std::string& error() const { return error_; }

 private:
  Result() = default;
  std::optional<T> value_;
  std::string error_;
};

// An input the user gave is unusable (bad file, bad flag value): exit code 2.
struct InputError {
  std::string message;
};

}  // namespace diffenv
