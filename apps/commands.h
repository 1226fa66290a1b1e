// The codedvo subcommands. Each Add*Command registers one CLI11 subcommand whose callback runs
// the stage and throws codedvo::Error on bad input; main() prints the error.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace codedvo::apps {

// Shared by all subcommands: what the run records store as info.command.
struct CommandContext {
  std::string command_line;  // argv joined by spaces.
};

// codedvo psf: PSF bank of a phase mask (optics).
void AddPsfCommand(CLI::App& app, const CommandContext& context);

// codedvo code: coded images from RGB + metric depth (optics).
void AddCodeCommand(CLI::App& app, const CommandContext& context);

// codedvo example: a built-in synthetic RGB-D frame written as a sequence folder.
void AddExampleCommand(CLI::App& app, const CommandContext& context);

// codedvo eval ate|rpe|depth: trajectory and depth-map errors (evaluator).
void AddEvalCommand(CLI::App& app, const CommandContext& context);

// codedvo table: merge result records into Markdown / LaTeX / CSV tables (evaluator).
void AddTableCommand(CLI::App& app, const CommandContext& context);

// codedvo plot trajectory|depth: benchmark figures (evaluator).
void AddPlotCommand(CLI::App& app, const CommandContext& context);

// codedvo scene info|export: inspect or export glTF / builtin scenes (scenes).
void AddSceneCommand(CLI::App& app, const CommandContext& context);

// codedvo render: path-trace a scene along a trajectory into a sequence folder (renderer).
void AddRenderCommand(CLI::App& app, const CommandContext& context);

// codedvo odometry: RGB-D visual odometry of a sequence into a TUM trajectory (odometry).
void AddOdometryCommand(CLI::App& app, const CommandContext& context);

// codedvo train: train the depth net into a run folder (evaluator/depthnet, libtorch module).
void AddTrainCommand(CLI::App& app, const CommandContext& context);

// codedvo predict: depth maps from a trained depth net (evaluator/depthnet, libtorch module).
void AddPredictCommand(CLI::App& app, const CommandContext& context);

// codedvo bench: the paper's benchmark pipeline (apps/pipeline/pipeline.h).
void AddBenchCommand(CLI::App& app, const CommandContext& context);

}  // namespace codedvo::apps
