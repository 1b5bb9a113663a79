#include "bench_report.h"

#include <cstring>

namespace geomocap::bench {
namespace {

class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  CollectingReporter(Medians* medians, Medians* cpu) : medians_(medians), cpu_(cpu) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      // A single repetition has no aggregates: its one run stands for the median.
      if (run.run_type == Run::RT_Iteration && run.repetitions <= 1) {
        (*medians_)[run.benchmark_name()] = run.GetAdjustedRealTime() * TimeUnitToNs(run.time_unit);
        if (cpu_) (*cpu_)[run.benchmark_name()] = run.GetAdjustedCPUTime() * TimeUnitToNs(run.time_unit);
        continue;
      }
      if (run.run_type != Run::RT_Aggregate || run.aggregate_name != "median") continue;
      std::string name = run.benchmark_name();
      const std::string suffix = "_median";
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        name.resize(name.size() - suffix.size());
      }
      (*medians_)[name] = run.GetAdjustedRealTime() * TimeUnitToNs(run.time_unit);
      if (cpu_) (*cpu_)[name] = run.GetAdjustedCPUTime() * TimeUnitToNs(run.time_unit);
    }
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  static double TimeUnitToNs(benchmark::TimeUnit unit) {
    switch (unit) {
      case benchmark::kNanosecond: return 1.0;
      case benchmark::kMicrosecond: return 1e3;
      case benchmark::kMillisecond: return 1e6;
      case benchmark::kSecond: return 1e9;
    }
    return 1.0;
  }
  Medians* medians_;
  Medians* cpu_;
};

bool HasFlag(int argc, char** argv, const char* prefix) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], prefix, std::strlen(prefix)) == 0) return true;
  }
  return false;
}

}  // namespace

Medians RunAll(int argc, char** argv, Medians* cpu) {
  std::vector<char*> args(argv, argv + argc);
  static char repetitions[] = "--benchmark_repetitions=5";
  static char aggregates[] = "--benchmark_report_aggregates_only=true";
  if (!HasFlag(argc, argv, "--benchmark_repetitions")) args.push_back(repetitions);
  if (!HasFlag(argc, argv, "--benchmark_report_aggregates_only")) args.push_back(aggregates);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  Medians medians;
  CollectingReporter reporter(&medians, cpu);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return medians;
}

}  // namespace geomocap::bench
