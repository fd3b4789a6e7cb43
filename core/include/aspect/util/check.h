#pragma once
// Broken invariants are programming errors: they stop the program with both values printed
// (the pbrt CHECK idiom). User-facing failures go through Expected instead.

#include <sstream>
#include <string>

namespace aspect::detail {
[[noreturn]] void checkFailed(const char* file, int line, const std::string& what);
}  // namespace aspect::detail

#define ASPECT_CHECK(cond)                                                                     \
  do {                                                                                         \
    if (!(cond)) ::aspect::detail::checkFailed(__FILE__, __LINE__, "CHECK(" #cond ") failed"); \
  } while (false)

#define ASPECT_CHECK_MSG(cond, msg)                                                    \
  do {                                                                                 \
    if (!(cond))                                                                       \
      ::aspect::detail::checkFailed(__FILE__, __LINE__,                                \
                                    std::string("CHECK(" #cond ") failed: ") + (msg)); \
  } while (false)

#define ASPECT_CHECK_OP(a, op, b)                                                          \
  do {                                                                                     \
    if (!((a)op(b))) {                                                                     \
      std::ostringstream aspect_check_os_;                                                 \
      aspect_check_os_ << "CHECK(" #a " " #op " " #b ") failed: " << (a) << " vs " << (b); \
      ::aspect::detail::checkFailed(__FILE__, __LINE__, aspect_check_os_.str());           \
    }                                                                                      \
  } while (false)

#define ASPECT_CHECK_EQ(a, b) ASPECT_CHECK_OP(a, ==, b)
#define ASPECT_CHECK_LT(a, b) ASPECT_CHECK_OP(a, <, b)
#define ASPECT_CHECK_LE(a, b) ASPECT_CHECK_OP(a, <=, b)
#define ASPECT_CHECK_GE(a, b) ASPECT_CHECK_OP(a, >=, b)
