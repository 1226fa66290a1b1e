#include <CLI/CLI.hpp>

#include "apps/commands.h"

namespace codedvo::apps {

void AddPsfCommand(CLI::App& app, const CommandContext& context) {
  app.add_subcommand("psf", "PSF bank of a phase mask (not implemented yet)");
}

}  // namespace codedvo::apps
