#pragma once
// The message of the InputError a callable throws, or a marker saying what happened instead, so a
// test can check both that the right error was thrown and what it says.
#include "gnssray/core/error.hpp"

#include <exception>
#include <string>

namespace gnssray::test {

template <typename F>
std::string inputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "NO EXCEPTION";
}

} // namespace gnssray::test
