// The vendored SGP4 reference implementation (third_party/sgp4, MIT), compiled as part of the
// orbits module. It is reached through a SYSTEM include directory (cmake/sgp4.cmake), which keeps
// its own warnings out of the project's -Werror build; GCC's flow warnings, reported after
// inlining where the system-header rule does not reach, are switched off for this file alone
// (the vendored code sets those variables on every path that reads them).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <SGP4.cpp>
