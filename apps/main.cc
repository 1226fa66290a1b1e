// codedvo: the one command-line entry point. Only this file catches exceptions (besides
// apps/flag_names.h's NamingFlags, which rethrows naming the flag): it prints one line and exits
// 2 for a bad command line, 1 for bad data (apps/flag_checks.h).
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/flag_checks.h"
#include "core/run_record.h"

int main(int argc, char** argv) {
  // Keep freed memory for reuse instead of unmapping it: batch stages allocate the same
  // frame-sized buffers for every frame, and on virtual machines the page faults of fresh memory
  // cost as much as the work (layered batch coding: 6.6 times fewer page faults, about 20% less
  // CPU). Allocations up to 32 MB (glibc's largest mmap threshold) come from the heap.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  codedvo::apps::CommandContext context;
  for (int i = 0; i < argc; ++i)
    context.command_line += (i ? " " : "") + std::string(argv[i]);

  CLI::App app{"codedvo: coded visual odometry toolkit (CodedVO, RA-L 2024)", "codedvo"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("codedvo ") + codedvo::CodedvoVersion());
  codedvo::apps::AddPsfCommand(app, context);
  codedvo::apps::AddCodeCommand(app, context);
  codedvo::apps::AddExampleCommand(app, context);
  codedvo::apps::AddEvalCommand(app, context);
  codedvo::apps::AddTableCommand(app, context);
  codedvo::apps::AddPlotCommand(app, context);
  codedvo::apps::AddSceneCommand(app, context);
  codedvo::apps::AddRenderCommand(app, context);
  codedvo::apps::AddOdometryCommand(app, context);
  codedvo::apps::AddTrainCommand(app, context);
  codedvo::apps::AddPredictCommand(app, context);
  codedvo::apps::AddBenchCommand(app, context);
  codedvo::apps::AddTypeChecks(&app);
  // Exit status: 0 success (and --help, --version), 2 a bad command line, 1 bad data or a
  // failed stage. Every error is one line on stderr.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version.
    std::fprintf(stderr, "codedvo: error: %s\n", codedvo::apps::UsageMessage(app, e).c_str());
    return 2;
  } catch (const codedvo::apps::UsageError& e) {
    std::fprintf(stderr, "codedvo: error: %s\n", codedvo::OneLine(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "codedvo: error: %s\n", codedvo::OneLine(e.what()).c_str());
    return 1;
  }
  return 0;
}
