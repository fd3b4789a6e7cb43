#pragma once
// Long operations report progress and can be cancelled; the callback is Qt-free so the editor and
// the CLI can both drive it.

#include <functional>

namespace aspect {

// Called with a fraction in [0, 1]; returning false asks the operation to stop early. Operations
// call it from one thread at a time (not necessarily the caller's), with fractions that never
// decrease.
using ProgressCallback = std::function<bool(double fraction)>;

}  // namespace aspect
