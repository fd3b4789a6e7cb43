#pragma once
// Failures that happen in normal use (a bad file, a non-manifold mesh) are values, not exceptions:
// every loader returns Expected<T>. std::expected is C++23; this is the small subset Aspect needs.

#include <string>
#include <utility>
#include <variant>

#include "aspect/util/check.h"

namespace aspect {

// What went wrong, phrased for the user: "fish.obj: face 12 (line 40): vertex 7 repeated".
struct Error {
  std::string message;
};

template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : state_(std::in_place_index<0>, std::move(value)) {}
  Expected(Error error) : state_(std::in_place_index<1>, std::move(error)) {}

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    ASPECT_CHECK_MSG(ok(), "value() of a failed Expected: " + std::get<1>(state_).message);
    return std::get<0>(state_);
  }
  const T& value() const& {
    ASPECT_CHECK_MSG(ok(), "value() of a failed Expected: " + std::get<1>(state_).message);
    return std::get<0>(state_);
  }
  T&& value() && {
    ASPECT_CHECK_MSG(ok(), "value() of a failed Expected: " + std::get<1>(state_).message);
    return std::get<0>(std::move(state_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    ASPECT_CHECK_MSG(!ok(), "error() of a successful Expected");
    return std::get<1>(state_);
  }

 private:
  std::variant<T, Error> state_;
};

// For operations that return nothing on success.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), failed_(true) {}
  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool failed_ = false;
};

}  // namespace aspect
