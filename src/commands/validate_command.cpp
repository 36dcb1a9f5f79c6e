// `piezoflag validate NAME`: a named validation case, its table and PASS/FAIL.
#include <algorithm>
#include <map>

#include <fmt/ranges.h>
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"
#include "piezoflag/errors.hpp"
#include "validation/cases.hpp"

namespace piezoflag::commands {

namespace {

/// The comparison table of one validation case; returns the exit status.
int print_validation(const validation::Report& rep) {
  fmt::print("validate {}: {}\n\n{:<32} {:>15} {:>15} {:>10} {:>10}  result\n", rep.name,
             rep.description, "quantity", "measured", "reference", "error", "tolerance");
  for (const auto& r : rep.rows)
    fmt::print("{:<32} {:>15.9g} {:>15.9g} {:>10.3g} {:>10.3g}  {}\n", r.quantity, r.measured,
               r.reference, r.error, r.tolerance, r.pass() ? "PASS" : "FAIL");
  fmt::print("\n{}\n", rep.pass() ? "PASS" : "FAIL");
  return rep.pass() ? 0 : 1;
}

/// `validate NAME [--re R] [--cells N]`.
struct ValidateCommand final : Command {
  CLI::App* cmd = nullptr;
  bool chosen() const override { return static_cast<bool>(*cmd); }
  std::string name;
  int re = 100, cells = 0;

  void add(CLI::App& app) override {
    cmd = app.add_subcommand("validate",
                             "named validation cases: table, PASS/FAIL, exit 1 on FAIL");
    std::string names;
    for (const auto& n : validation::validation_names())
      names += (names.empty() ? "" : ", ") + n;
    cmd->add_option("name", name, "one of: " + names)->required();
    cmd->add_option("--re", re,
                    "cavity: Reynolds number (100 or 1000, Ghia's tables); cylinder: 100 or 200")
        ->check(in_range(1, 1e6));
    cmd->add_option("--cells", cells,
                    "cavity: cells per side (default 128); cylinder: cells per diameter "
                    "(default 40 at Re 100, 80 at Re 200)")
        ->check(in_range(8, 2048));
  }
  int execute() override {
    check_reynolds_number();
    return print_validation(validation::run_validation(name, re, cells));
  }
  /// --re names a published table: only the Reynolds numbers a case has data for.
  void check_reynolds_number() const {
    const std::map<std::string, std::vector<int>> tables = {{"cavity", {100, 1000}},
                                                            {"cylinder", {100, 200}}};
    const auto it = tables.find(name);
    const bool given = cmd->count("--re") > 0;
    if (it == tables.end()) {
      if (given) throw InputError(fmt::format("validate {}: --re applies to cavity and cylinder only", name));
      return;
    }
    if (std::find(it->second.begin(), it->second.end(), re) == it->second.end())
      throw InputError(fmt::format("validate {} --re {}: allowed values {} (the published tables)",
                                   name, re, fmt::join(it->second, ", ")));
  }
};

} // namespace

std::unique_ptr<Command> make_validate_command() { return std::make_unique<ValidateCommand>(); }

} // namespace piezoflag::commands
