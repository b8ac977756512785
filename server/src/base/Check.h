// CHECK macros for programming errors (invariants), in the spirit of pbrt-v4's check.h: they are
// always on, print both operands and abort. User-caused errors are InputError, never a CHECK.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>

#define VICINITY_CHECK(cond)                                                                 \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);           \
      std::abort();                                                                          \
    }                                                                                        \
  } while (false)

#define VICINITY_CHECK_OP(a, op, b)                                                          \
  do {                                                                                       \
    const auto& check_a_ = (a);                                                              \
    const auto& check_b_ = (b);                                                              \
    if (!(check_a_ op check_b_)) {                                                           \
      std::ostringstream check_msg_;                                                         \
      check_msg_ << #a " " #op " " #b " with " #a " = " << check_a_ << ", " #b " = " << check_b_; \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__,                   \
                   check_msg_.str().c_str());                                                \
      std::abort();                                                                          \
    }                                                                                        \
  } while (false)

#define VICINITY_CHECK_EQ(a, b) VICINITY_CHECK_OP(a, ==, b)
#define VICINITY_CHECK_LT(a, b) VICINITY_CHECK_OP(a, <, b)
#define VICINITY_CHECK_LE(a, b) VICINITY_CHECK_OP(a, <=, b)
