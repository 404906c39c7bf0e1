// The message a loader refuses an input with, or "(no error)": for tests of readers' errors.
#pragma once

#include <string>
#include <utility>

#include "core/error.h"

namespace nook::testing {

template <typename Load>
std::string LoadErrorOf(Load&& load) {
  try {
    std::forward<Load>(load)();
  } catch (const InputError& error) {
    return error.what();
  }
  return "(no error)";
}

}  // namespace nook::testing
