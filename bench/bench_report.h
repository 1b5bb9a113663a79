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
Medians RunAll(int argc, char** argv);

}  // namespace geomocap::bench
