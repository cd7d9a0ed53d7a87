#pragma once
// Whether this test binary runs under AddressSanitizer (the clang ASan + UBSan build of .ci/run).
//
// Instrumented code runs 10-20 times slower, so the heaviest comparisons (whole grids per ray
// against the coherent sweep, fitting planes to a 120 m canyon, every subset of a large
// constellation) check a smaller case there: the same code paths with fewer receivers, a shorter
// scene or fewer repetitions. The sanitizers look for memory errors and undefined behaviour along
// those paths, which the smaller case still takes; the full cases run in the Release build of the
// same CI (scripts/test.sh), which is where their numbers are checked in full.

namespace gnssray::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

/// `full` in a normal build, `sanitized` under the sanitizers.
template <class T>
constexpr T unlessSanitized(T full, T sanitized) {
  return kSanitized ? sanitized : full;
}

} // namespace gnssray::test
