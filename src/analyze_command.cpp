#include "analyze_command.hpp"

#include "config.hpp"

namespace piezoflag {

nlohmann::json analyze_run(const std::filesystem::path& dir, const analysis::AnalyzeOptions& opt) {
  // Checked before the case is parsed, so that a directory that is no run directory at
  // all says so rather than "cannot open case file".
  analysis::check_run_directory(dir);
  const Params p = load_case((dir / "config.toml").string());
  return analysis::analyze_run_output(dir, p, opt);
}

} // namespace piezoflag
