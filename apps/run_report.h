// DIR/index.html of `nook run`: one offline page linking every deliverable, with the key pictures
// and numbers.
#pragma once

#include <filesystem>

#include "apps/pipeline.h"
#include "core/mission.h"

namespace nook::cli {

// Reads what the stages wrote under `out` (plan/plan.json, evaluation/coverage.json, ...) and writes
// out/index.html atomically; returns its path. Missing deliverables are listed as missing.
std::filesystem::path WriteRunReport(const Mission& mission, const std::filesystem::path& out,
                                     const PipelineSummary& summary);

}  // namespace nook::cli
