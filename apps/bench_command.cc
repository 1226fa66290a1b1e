// codedvo bench: the paper's benchmark pipeline (apps/pipeline/pipeline.h) from one command.
// --profile picks the defaults (quick or paper), --config overrides them key by key, and OUT/
// receives the sequences, the stage records (OUT/stages/) and the run record OUT/run.json:
// version, profile, configuration, machine, every stage's wall time and the peak memory.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/flag_checks.h"
#include "apps/pipeline/pipeline.h"
#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/limits.h"
#include "core/progress.h"
#include "core/run_record.h"

#ifndef CODEDVO_SHARED_DIR
#define CODEDVO_SHARED_DIR "../shared"
#endif

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

struct BenchFlags {
  std::string config;
  std::string profile = "quick";
  fs::path out;
  std::string shared = CODEDVO_SHARED_DIR;
  int threads = 0;
  std::string until = "figures";
  std::string shard = "0/1";
  fs::path dataset;
  bool quiet = false;
};

// The CPU's model name (/proc/cpuinfo), or "unknown".
std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos)
      return line.substr(line.find(':') + 2);
  return "unknown";
}

double PeakMemoryMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux: kilobytes.
}

PipelineRun ResolveRun(const BenchFlags& f) {
  PipelineRun run;
  run.profile = f.profile;
  run.config = PipelineConfig::ForProfile(f.profile);
  if (!f.config.empty())
    PipelineConfig::Table().ReadJson(ReadJsonFile(f.config), f.config, &run.config);
  run.config.Check();
  run.out = f.out;
  run.shared = f.shared;
  run.threads = f.threads;
  run.progress = !f.quiet && StderrIsTerminal();
  run.until = f.until;
  run.dataset = f.dataset;
  ParseShard(f.shard, &run.shard_index, &run.shard_count);
  return run;
}

void RunBench(const BenchFlags& f, const CommandContext& context) {
  const PipelineRun run = ResolveRun(f);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<StageResult> stages = RunPipeline(run, [&](const StageResult& r) {
    if (f.quiet) return;
    if (r.skipped)
      std::printf("  %-36s skipped (inputs and settings unchanged)\n", r.name.c_str());
    else
      std::printf("  %-36s %8.1f s\n", r.name.c_str(), r.seconds);
    std::fflush(stdout);
  });
  RunRecord record;
  record.stage = "bench";
  record.inputs = {{"config", f.config}, {"shared", f.shared}, {"dataset", f.dataset.string()}};
  record.options = PipelineConfig::Table().ToJson(run.config);
  record.options["profile"] = run.profile;
  record.options["until"] = run.until;
  record.options["shard"] = f.shard;
  record.outputs = {run.out.string()};
  record.stats = {
      {"machine", {{"cores", std::thread::hardware_concurrency()}, {"cpu", CpuModel()}}},
      {"threads", f.threads},
      {"seconds", SecondsSince(start)},
      {"peak_memory_mb", PeakMemoryMb()},
      {"stages", nlohmann::json::array()}};
  for (const StageResult& s : stages)
    record.stats["stages"].push_back(s.ToJson());
  const fs::path record_file =
      run.out / ("run" + ShardRecordSuffix(run.shard_index, run.shard_count));
  WriteRunRecord(record_file, context.command_line, record);
  if (f.quiet) return;
  if (run.shard_count > 1) {
    std::printf("codedvo bench: shard %s: %zu stage(s) in %.1f s; %s\n", f.shard.c_str(),
                stages.size(), SecondsSince(start), record_file.string().c_str());
    return;
  }
  if (fs::exists(run.out / "tables.md"))
    std::printf("\n%s\n", ReadTextFile(run.out / "tables.md").c_str());
  std::printf("codedvo bench: %zu stage(s) in %.1f s\n", stages.size(), SecondsSince(start));
  for (const char* file : {"tables.md", "tables.tex", "results.csv", "run.json"})
    if (fs::exists(run.out / file)) std::printf("  %s\n", (run.out / file).string().c_str());
  for (const StageResult& s : stages)
    if (s.name == "figures" && s.stats.contains("figures"))
      for (const auto& figure : s.stats["figures"])
        std::printf("  %s\n", (run.out / figure.get<std::string>()).string().c_str());
}

}  // namespace

void AddBenchCommand(CLI::App& app, const CommandContext& context) {
  auto f = std::make_shared<BenchFlags>();
  CLI::App* c = app.add_subcommand(
      "bench", "The paper's benchmark: render, code, train, predict, track, score, tabulate");
  c->add_option("--config", f->config, "JSON file over the profile (bench/paper.json)");
  c->add_option("--profile", f->profile, "Defaults: quick (CPU, minutes) or paper")
      ->check(CLI::IsMember(kPipelineProfiles))
      ->capture_default_str();
  c->add_option("--out", f->out, "Results folder")->required();
  c->add_option("--shared", f->shared, "Shared data folder (the published bank's home)")
      ->capture_default_str();
  c->add_option("--threads", f->threads,
                "Worker threads (0 = all cores); outputs do not depend on it")
      ->check(IntegerIn(0, kMaxThreads))
      ->capture_default_str();
  c->add_option("--until", f->until, "The last stage to run")
      ->check(CLI::IsMember(kPipelineStages))
      ->capture_default_str();
  c->add_option("--dataset", f->dataset,
                "ICL-NUIM sequences (TUM-compatible form: a sequence folder or a folder of them) "
                "to test on instead of the rendered test scenes; never written to")
      ->type_name("DIR");
  c->add_option("--shard", f->shard,
                "i/N: run frames i mod N of the frame-parallel stages (render, code, predict) "
                "only, as one task of an array job (with --until render, code or predict)")
      ->capture_default_str();
  c->add_flag("--quiet", f->quiet, "No progress or summary");
  c->callback([f, &context] { RunBench(*f, context); });
}

}  // namespace codedvo::apps
