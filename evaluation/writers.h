// Per-triangle outputs of an evaluation: triangles.csv and coverage.ply, plus the colour maps the
// PLY and the report share (docs/evaluation.md "Outputs").
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/mesh.h"
#include "evaluation/evaluate.h"

namespace nook::evaluation {

using Rgb = std::array<uint8_t, 3>;

// GSD colour: blue (<= 0.5 x target) through green (target) and yellow to red (>= 2 x target);
// grey when not seen.
Rgb GsdColor(const TriangleMetrics& m, double target_gsd_m);
// View-count colour: grey 0, red 1, orange 2, yellow 3-4, green 5-8, blue 9 or more.
Rgb ViewsColor(const TriangleMetrics& m);
// Covered green, uncovered target red, not in the target light grey.
Rgb CoveredColor(const TriangleMetrics& m, bool in_target);

// One row per triangle; header names every column (docs/evaluation.md lists them).
std::string TrianglesCsv(const Mesh& mesh, const Evaluation& evaluation);

// Binary little-endian PLY: float vertices relative to the mesh origin (in a comment), per-face
// colour by GSD and the scalar properties views, gsd_m, median_gsd_m, covered, target, reason.
std::string CoveragePly(const Mesh& mesh, const Evaluation& evaluation);

}  // namespace nook::evaluation
