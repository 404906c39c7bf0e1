// Fuzzes the plan.json reader (nook check, render, evaluate read it): bytes -> ReadPlan.
#include "core/error.h"
#include "core/plan.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = nook::fuzz::WriteInput("plan.json", data, size);
  try {
    (void)nook::ReadPlan(path);
  } catch (const nook::InputError&) {
  }
  return 0;
}
