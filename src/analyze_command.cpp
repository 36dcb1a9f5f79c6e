#include "analyze_command.hpp"

#include <fstream>

#include "config.hpp"
#include "output/run_lock.hpp"

namespace piezoflag {

nlohmann::json analyze_run(const std::filesystem::path& dir, const postprocess::AnalyzeOptions& opt) {
  // Checked before the case is parsed, so that a directory that is no run directory at
  // all says so rather than "cannot open case file".
  postprocess::check_run_directory(dir);
  // Not while a run (or another analysis) writes the directory: its files would change
  // under the analysis, and analysis.json would describe data that is not there yet.
  const output::RunDirectoryLock lock(dir, "analyze");
  // A summary that still says "run in progress" with no one writing: the run was killed.
  output::resolve_interrupted(dir, true);
  const Params p = load_case((dir / "config.toml").string());
  // A branch's record before its switch belongs to its source's case: the window is found
  // after the switch.
  postprocess::AnalyzeOptions o = opt;
  {
    std::ifstream in(dir / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
    if (s.is_object() && s.contains("branched_at") && s["branched_at"].is_number())
      o.after = s["branched_at"].get<double>();
  }
  return postprocess::analyze_run_output(dir, p, o);
}

} // namespace piezoflag
