// nook compare DIR...: plans (plan.json) and evaluations (coverage.json) side by side: photos,
// path length, climb, time, energy, coverage, GSD p50/p95. Markdown on stdout; --out writes
// compare.json, compare.md and compare.html.
#include <cstdio>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/stages.h"

namespace nook::cli {

Command MakeCompareCommand() {
  return {"compare", "compare plans and evaluations side by side (JSON, Markdown, HTML)",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook compare: plans and evaluations side by side", "nook compare");
            std::vector<std::string> inputs;
            std::string out_dir;
            app.add_option("inputs", inputs, "evaluation folders (coverage.json), plan folders (plan.json) or files")
                ->required()->expected(1, -1);
            app.add_option("--out", out_dir, "write compare.json, compare.md and compare.html here");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            const std::string markdown = RunCompareStage(inputs, out_dir);
            std::fputs(markdown.c_str(), stdout);
            return 0;
          }};
}

}  // namespace nook::cli
