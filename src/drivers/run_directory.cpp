#include "drivers/run_directory.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include <unistd.h>

#include "config.hpp"
#include "output/atomic_file.hpp"
#include "output/run_lock.hpp"
#include "output/summary_json.hpp"
#include "piezoflag/errors.hpp"
#include "util/provenance.hpp"

namespace piezoflag {

void begin_run_directory(const Params& p, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw InputError(
        fmt::format("cannot create run directory '{}': {}", dir.string(), ec.message()));
  set_provenance_case(resolved_toml(p)); // every file of this run carries its case
  output::write_json_atomically(dir / "summary.json",
                                {{"status", "partial"},
                                 {"reason", output::in_progress_reason(::getpid())},
                                 {"provenance", provenance()}});
  // Atomic like every other whole file of the run directory: a restart reads config.toml
  // back, and a run killed while writing it must not leave half a case there. An
  // unwritable directory is the user's to fix: InputError (exit 2), as before.
  try {
    output::write_text_atomically(dir / "config.toml", resolved_toml(p));
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

void mark_run_in_progress(const std::filesystem::path& dir) {
  output::write_json_atomically(
      dir / "summary.json",
      {{"status", "partial"}, {"reason", output::in_progress_reason(::getpid())}});
}

} // namespace piezoflag
