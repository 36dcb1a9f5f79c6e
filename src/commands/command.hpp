#pragma once
/// \file command.hpp
/// The one shape of a subcommand. Each lives in its own file of src/commands/: it declares
/// its options on the command line (add), says whether the user chose it (chosen), and
/// runs (execute), returning the exit status; bad input throws InputError, which main
/// turns into exit 2. The work a command does lives in the layers below (drivers/,
/// sweep/, postprocess/, validation/, bench/) or beside it (NAME_command.hpp where tests
/// call the command's function directly).

#include <CLI/CLI.hpp>

#include <memory>
#include <vector>

namespace piezoflag::commands {

class Command {
public:
  virtual ~Command() = default;
  virtual void add(CLI::App& app) = 0;
  virtual bool chosen() const = 0;
  virtual int execute() = 0;
};

std::unique_ptr<Command> make_run_command();
std::unique_ptr<Command> make_validate_command();
std::unique_ptr<Command> make_bench_command();
std::unique_ptr<Command> make_analyze_command();
std::unique_ptr<Command> make_design_command();
std::unique_ptr<Command> make_sweep_command();
std::unique_ptr<Command> make_keys_command();
std::unique_ptr<Command> make_converge_command();
std::unique_ptr<Command> make_map_error_command();
std::unique_ptr<Command> make_optimize_command();

/// Every subcommand, in the order of the help text.
inline std::vector<std::unique_ptr<Command>> all_commands() {
  std::vector<std::unique_ptr<Command>> all;
  all.push_back(make_run_command());
  all.push_back(make_validate_command());
  all.push_back(make_bench_command());
  all.push_back(make_analyze_command());
  all.push_back(make_design_command());
  all.push_back(make_sweep_command());
  all.push_back(make_keys_command());
  all.push_back(make_converge_command());
  all.push_back(make_map_error_command());
  all.push_back(make_optimize_command());
  return all;
}

} // namespace piezoflag::commands
