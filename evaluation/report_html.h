// report.html: the page a person reads first. Self-contained and offline (no external URL): the
// summary, pictures of the proxy coloured by GSD, view count and covered from above, the south
// and the east (software-rasterised PNGs inline, the path drawn over the top view), inline SVG
// histograms, the per-object, per-face and per-group tables and the warnings.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/mesh.h"
#include "core/plan.h"
#include "evaluation/evaluate.h"

namespace nook::evaluation {

// `coverage`: CoverageJson(plan, mesh, evaluation). `picture_size_px`: longest side of each picture.
std::string ReportHtml(const Plan& plan, const Mesh& mesh, const Evaluation& evaluation,
                       const nlohmann::ordered_json& coverage, int picture_size_px = 420);

}  // namespace nook::evaluation
