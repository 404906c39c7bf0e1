// Fuzzes the mission reader: bytes -> LoadMission (regular file check, size cap, strict JSON with
// depth limit and duplicate keys, every field's range) -> the model checks on a 10 m box.
#include "core/error.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/mission_checks.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const nook::Mesh box = nook::LoadMesh(nook::fuzz::WorkDir() / "box.obj");
  const auto path = nook::fuzz::WriteInput("mission.json", data, size);
  try {
    const nook::Mission mission = nook::LoadMission(path);
    (void)nook::CheckMissionAgainstModel(mission, box);
  } catch (const nook::InputError&) {
    // the expected refusal
  }
  return 0;
}
