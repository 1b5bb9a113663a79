// Running independent jobs (one sequence each) on every core, with one job's failure reported
// and the others carrying on.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "geomocap/core/status.h"

namespace geomocap::pipeline {

struct ParallelOptions {
  int jobs = 0;  // worker threads; 0 = std::thread::hardware_concurrency() (at least 1)
};

// Called on the calling thread's behalf from workers after each finished job, serialised (never
// two at once): (jobs finished, jobs in all, index of the job just finished, its status).
using JobProgress = std::function<void(size_t done, size_t total, size_t index, const Status& status)>;

// Runs job(i) for i in [0, count) on a pool of threads; returns every job's status in index
// order. A job that returns an error (or throws) does not stop the others; an exception is
// turned into an Internal status naming the job. `should_stop` (optional) is polled before each
// job starts: once it returns true, jobs not yet started get Cancelled.
std::vector<Status> RunParallel(size_t count, const std::function<Status(size_t index)>& job,
                                const ParallelOptions& options = {}, const JobProgress& progress = {},
                                const std::function<bool()>& should_stop = {});

}  // namespace geomocap::pipeline
