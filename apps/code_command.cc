#include <CLI/CLI.hpp>

#include "apps/commands.h"

namespace codedvo::apps {

void AddCodeCommand(CLI::App& app, const CommandContext& context) {
  app.add_subcommand("code", "coded images from RGB + metric depth (not implemented yet)");
}

}  // namespace codedvo::apps
