// nook compare DIR...: plans (plan.json) and evaluations (coverage.json) side by side: photos,
// path length, climb, time, energy, coverage, GSD p50/p95. Markdown on stdout; --out writes
// compare.json, compare.md and compare.html.
#include <cstdio>
#include <filesystem>
#include <set>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/file_util.h"
#include "evaluation/compare.h"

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
            std::vector<evaluation::CompareEntry> entries;
            for (const std::string& input : inputs) entries.push_back(evaluation::LoadCompareEntry(input));
            // Folders of the same name (run1/eval, run2/eval): label them by the paths as given.
            std::set<std::string> labels;
            for (const auto& entry : entries) labels.insert(entry.label);
            if (labels.size() < entries.size()) {
              for (auto& entry : entries) entry.label = entry.source;
            }
            const std::string markdown = evaluation::CompareMarkdown(entries);
            std::fputs(markdown.c_str(), stdout);
            if (!out_dir.empty()) {
              const std::filesystem::path dir(out_dir);
              CreateDirectories(dir);
              WriteFileAtomically(dir / "compare.json", evaluation::CompareJson(entries).dump(1) + "\n");
              WriteFileAtomically(dir / "compare.md", markdown);
              WriteFileAtomically(dir / "compare.html", evaluation::CompareHtml(entries));
            }
            return 0;
          }};
}

}  // namespace nook::cli
