// `piezoflag keys`: the case-file key reference from the parser's schema.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands/cli_numbers.hpp"
#include "commands/command.hpp"
#include "piezoflag/errors.hpp"
#include "config.hpp"

namespace piezoflag::commands {

namespace {

/// `keys`: the case-file key reference (docs/case-keys.md) from the parser's schema.
struct KeysCommand final : Command {
  CLI::App* cmd = nullptr;
  bool chosen() const override { return static_cast<bool>(*cmd); }
  void add(CLI::App& app) override {
    cmd = app.add_subcommand("keys",
                             "print the case-file key reference (docs/case-keys.md) as Markdown");
  }
  int execute() override {
    fmt::print("{}", case_key_reference_markdown());
    return 0;
  }
};

} // namespace

std::unique_ptr<Command> make_keys_command() { return std::make_unique<KeysCommand>(); }

} // namespace piezoflag::commands
