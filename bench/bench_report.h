// Shared plumbing of the benchmark programs: sensible defaults for repetitions, a reporter that
// keeps the median of every benchmark, and ratio tables against a baseline from the same run.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace geomocap::bench {

// Median real time per iteration, in nanoseconds, by benchmark name (without "_median").
using Medians = std::map<std::string, double>;

// Runs every registered benchmark. Adds --benchmark_repetitions=5 and aggregate-only output
// unless the command line sets them. Returns the medians, or an empty map when the run was
// only a listing.
// `cpu`, when given, receives the median CPU time per iteration of the benchmark's thread (the
// figure a loaded machine disturbs least for single-threaded work).
Medians RunAll(int argc, char** argv, Medians* cpu = nullptr);

}  // namespace geomocap::bench
