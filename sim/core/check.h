// DRAPE_CHECK: programmer-error assertion that stays on in release builds.
#pragma once

#include <cstdio>
#include <cstdlib>

/// Prints file:line and the failed condition to stderr, then aborts.
#define DRAPE_CHECK(cond)                                                        \
  do {                                                                           \
    if (!(cond)) {                                                               \
      std::fprintf(stderr, "%s:%d: DRAPE_CHECK failed: %s\n", __FILE__, __LINE__, \
                   #cond);                                                       \
      std::abort();                                                              \
    }                                                                            \
  } while (0)
