#include "drivers/run_directory.hpp"

#include <fmt/format.h>

#include <fstream>

#include "config.hpp"
#include "output/summary_json.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag {

void begin_run_directory(const Params& p, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw InputError(
        fmt::format("cannot create run directory '{}': {}", dir.string(), ec.message()));
  output::write_json_atomically(dir / "summary.json",
                                {{"status", "partial"}, {"reason", "run in progress"}});
  std::ofstream cfg(dir / "config.toml");
  cfg << resolved_toml(p);
  if (!cfg) throw InputError(fmt::format("cannot write '{}'", (dir / "config.toml").string()));
}

} // namespace piezoflag
