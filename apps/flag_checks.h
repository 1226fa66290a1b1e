// Flag values and command-line errors, one convention: a bad command line is one line
//   codedvo: error: --frames: 'abc' is not an integer
// and exit status 2 (usage); bad data is exit status 1 (README "Errors and exit status").
// CLI11's own messages are rewritten to it (UsageMessage); typed flags get validators whose
// messages follow it (AddTypeChecks, IntegerIn, NumberAbove, NumberAtLeast).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "core/error.h"

namespace codedvo::apps {

// A command line that is wrong in itself (a flag value out of range, conflicting flags): exit
// status 2. Thrown by apps/ only; main() prints it as any Error.
class UsageError : public Error {
 public:
  using Error::Error;
};

// Validator: an integer in [min, max]. Messages: "'abc' is not an integer", "must be in [0,
// 1024], got -1" (or "must be >= 0, got -1" when max is INT_MAX or more).
CLI::Validator IntegerIn(long long min, long long max);

// --shard's "i/N" -> (i, N), 0 <= i < N. Throws UsageError naming the flag and value otherwise.
void ParseShard(const std::string& text, int* index, int* count);

// The ending of a run record's name: ".json" for an unsharded run, ".shard-i-of-N.json" for
// shard i of N, so that the tasks of an array job, which run at once, keep a record each.
std::string ShardRecordSuffix(int index, int count);

// Validator: a number (strtod syntax, "inf" and "nan" included): "'abc' is not a number".
CLI::Validator IsNumber();

// Validator: a finite number > min ("must be > 0, got -1").
CLI::Validator NumberAbove(double min);

// Validator: a finite number >= min ("must be >= 0, got -1").
CLI::Validator NumberAtLeast(double min);

// Adds, to every option of app and of its subcommands whose type is an integer or a number, a
// validator that rejects text that is not one ("'abc' is not an integer", "... not a number";
// unsigned options also reject a sign). Call after every option is added.
void AddTypeChecks(CLI::App* app);

// CLI11's parse error as one line in our convention (no "Run with --help" line, newlines
// folded), e.g. "--frames: a value is required", "a subcommand is required (psf, code, ...)".
std::string UsageMessage(const CLI::App& app, const CLI::ParseError& error);

}  // namespace codedvo::apps
