// piezoflag: the command line. Each subcommand is a commands::Command in its own file of
// src/commands/ that declares its options (add) and runs (execute). One try/catch: bad
// input exits 2, a solver that gave up exits 3 (its partial results are kept and marked),
// anything else exits 1.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "commands/command.hpp"
#include "output/hdf5_errors.hpp"
#include "piezoflag/errors.hpp"
#include "util/provenance.hpp"
#include "util/stop_request.hpp"

using namespace piezoflag;

namespace {

/// The misspelt subcommand of a command that requires one, with the choices ("" when
/// the words are known): CLI11 would only say "A subcommand is required".
std::string unknown_subcommand(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  std::string path = "piezoflag";
  for (int i = 1; i < argc && level->get_require_subcommand_min() > 0; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return {}; // an option: CLI11 reports on it
    CLI::App* next = nullptr;
    std::vector<std::string> names;
    for (CLI::App* sub : level->get_subcommands([](CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
      if (sub->check_name(word)) next = sub;
    }
    if (!next)
      return fmt::format("{}: unknown subcommand '{}'; one of: {}", path, word,
                         fmt::join(names, ", "));
    level = next;
    path += " " + word;
  }
  return {};
}

/// OpenMP threads that wait for work spin on their core (libgomp: about 300000 spins
/// before they sleep). On a machine where another process wants that core, the spinning
/// thread and the one doing the work take turns, and a 2-thread run was 15x slower than on
/// an idle machine. So unless the user chose a wait policy, the program asks for passive
/// waiting (threads sleep at once). libgomp reads its environment when it is loaded,
/// before main, so the setting takes effect by executing the program again with it; if
/// that fails the run goes on as it is. How many threads the fluid uses is then measured
/// as it runs (fluid/thread_governor.hpp; docs/reliability.md "Shared machines").
void share_the_machine(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (::setenv("OMP_WAIT_POLICY", "passive", 1) == 0) ::execv("/proc/self/exe", argv);
}

} // namespace

int main(int argc, char** argv) {
  share_the_machine(argv);
  output::silence_hdf5_errors(); // HDF5 failures reach the user as our messages only
  report_file_size_limits();
  CLI::App app{"piezoflag: piezoelectric flag energy harvesters (structure, circuit, flow)"};
  app.set_version_flag("--version", version_line(), "print the version and git describe");
  app.require_subcommand(1);
  const std::vector<std::unique_ptr<commands::Command>> all = commands::all_commands();
  for (const auto& c : all)
    c->add(app);

  if (const std::string unknown = unknown_subcommand(app, argc, argv); !unknown.empty()) {
    fmt::print(stderr, "error: {}\n", unknown);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    for (const auto& c : all)
      if (c->chosen()) return c->execute();
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const SolverError& e) {
    fmt::print(stderr, "solver error: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    // After a failed write (a full disk, a file size limit) HDF5 1.10 crashes in its own
    // termination (H5F__close_cb from H5close at exit): every file of the run is closed
    // by now, so leave without the library's exit handlers.
    std::fflush(nullptr);
    std::_Exit(1);
  }
  return 0;
}
