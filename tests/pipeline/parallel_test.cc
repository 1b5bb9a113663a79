#include "geomocap/pipeline/parallel.h"

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

namespace geomocap::pipeline {
namespace {

TEST(RunParallel, RunsEveryJobOnceAndKeepsOrder) {
  std::atomic<int> calls{0};
  const auto results = RunParallel(
      100,
      [&](size_t i) {
        ++calls;
        return i % 7 == 3 ? DataError("job " + std::to_string(i) + " failed") : Status::Ok();
      },
      ParallelOptions{4});
  EXPECT_EQ(calls.load(), 100);
  ASSERT_EQ(results.size(), 100u);
  for (size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].ok(), i % 7 != 3) << i;
    if (!results[i].ok()) {
      EXPECT_EQ(results[i].message(), "job " + std::to_string(i) + " failed");
    }
  }
}

TEST(RunParallel, UsesSeveralThreadsAndReportsProgressSerially) {
  std::mutex m;
  std::set<std::thread::id> threads;
  std::vector<size_t> done_counts;
  RunParallel(
      16,
      [&](size_t) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::lock_guard<std::mutex> lock(m);
        threads.insert(std::this_thread::get_id());
        return Status::Ok();
      },
      ParallelOptions{3}, [&](size_t done, size_t total, size_t, const Status&) {
        EXPECT_EQ(total, 16u);
        done_counts.push_back(done);
      });
  EXPECT_GE(threads.size(), 2u);
  ASSERT_EQ(done_counts.size(), 16u);
  for (size_t i = 0; i < done_counts.size(); ++i) EXPECT_EQ(done_counts[i], i + 1);
}

TEST(RunParallel, ExceptionsBecomeStatusesAndStopCancelsTheRest) {
  const auto thrown = RunParallel(3, [](size_t i) -> Status {
    if (i == 1) throw std::runtime_error("boom");
    return Status::Ok();
  });
  EXPECT_TRUE(thrown[0].ok());
  EXPECT_EQ(thrown[1].code(), StatusCode::kInternal);
  EXPECT_NE(thrown[1].message().find("boom"), std::string::npos);
  std::atomic<int> started{0};
  const auto stopped = RunParallel(
      50, [&](size_t) { ++started; return Status::Ok(); }, ParallelOptions{1}, {}, [&] { return started >= 5; });
  EXPECT_EQ(started.load(), 5);
  EXPECT_EQ(stopped[10].code(), StatusCode::kCancelled);
}

TEST(RunParallel, ZeroJobs) { EXPECT_TRUE(RunParallel(0, [](size_t) { return Status::Ok(); }).empty()); }

}  // namespace
}  // namespace geomocap::pipeline
