#include "geomocap/pipeline/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

namespace geomocap::pipeline {

std::vector<Status> RunParallel(size_t count, const std::function<Status(size_t index)>& job,
                                const ParallelOptions& options, const JobProgress& progress,
                                const std::function<bool()>& should_stop) {
  std::vector<Status> results(count);
  if (count == 0) return results;
  int workers = options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
  workers = std::clamp(workers, 1, static_cast<int>(std::min<size_t>(count, 256)));
  std::atomic<size_t> next{0};
  std::mutex report_mutex;
  size_t done = 0;
  auto work = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= count) return;
      Status status;
      if (should_stop && should_stop()) {
        status = CancelledError("job " + std::to_string(i) + " not started: interrupted");
      } else {
        try {
          status = job(i);
        } catch (const std::exception& e) {
          status = InternalError("job " + std::to_string(i) + " threw: " + e.what());
        } catch (...) {
          status = InternalError("job " + std::to_string(i) + " threw an unknown exception");
        }
      }
      std::lock_guard<std::mutex> lock(report_mutex);
      results[i] = status;
      ++done;
      if (progress) progress(done, count, i, status);
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<size_t>(workers - 1));
  for (int t = 1; t < workers; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  return results;
}

}  // namespace geomocap::pipeline
