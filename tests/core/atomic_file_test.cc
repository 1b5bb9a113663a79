#include "geomocap/core/atomic_file.h"

#include <sys/resource.h>

#include <csignal>

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

using test::CountFiles;

TEST(AtomicFile, CommitMovesTheCompleteFileIntoPlace) {
  const fs::path dir = test::MakeTempDir("atomic");
  const fs::path out = dir / "out.csv";
  AtomicFile f;
  ASSERT_TRUE(f.Open(out).ok());
  f.Write("a,b\n");
  EXPECT_FALSE(fs::exists(out));  // nothing visible until committed
  f.Write("1,2\n");
  ASSERT_TRUE(f.Commit().ok());
  EXPECT_EQ(Slurp(out), "a,b\n1,2\n");
  EXPECT_EQ(CountFiles(dir), 1u);
  fs::remove_all(dir);
}

TEST(AtomicFile, AbandonedFileLeavesNothingAndKeepsTheOldFile) {
  const fs::path dir = test::MakeTempDir("atomic");
  const fs::path out = dir / "out.csv";
  ASSERT_TRUE(WriteFileAtomically(out, "old").ok());
  {
    AtomicFile f;
    ASSERT_TRUE(f.Open(out).ok());
    f.Write("new but unfinished");
  }  // destroyed without Commit
  EXPECT_EQ(Slurp(out), "old");
  EXPECT_EQ(CountFiles(dir), 1u);
  fs::remove_all(dir);
}

TEST(AtomicFile, MissingDirectoryIsANamedError) {
  AtomicFile f;
  const Status s = f.Open("/nonexistent-geomocap-dir/out.csv");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-geomocap-dir/out.csv"), std::string::npos);
}

TEST(AtomicFile, FullDiskIsReportedAndLeavesNothing) {
  // A file-size limit makes writes past 64 KiB fail (EFBIG) as a full disk would (ENOSPC).
  const fs::path dir = test::MakeTempDir("atomic-full");
  const fs::path out = dir / "big.csv";
  struct rlimit old_limit {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  AtomicFile f;
  Status s = f.Open(out);
  if (s.ok()) {
    const std::string chunk(4096, 'x');
    for (int i = 0; i < 64; ++i) f.Write(chunk);
    s = f.Commit();
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("big.csv"), std::string::npos) << s.message();
  EXPECT_EQ(CountFiles(dir), 0u);  // neither the output nor a temporary file remains
  fs::remove_all(dir);
}

TEST(AtomicFile, TemporaryPathKeepsTheExtension) {
  const fs::path t = TemporaryPathFor("/a/b/frame.png");
  EXPECT_EQ(t.parent_path(), fs::path("/a/b"));
  EXPECT_EQ(t.extension(), ".png");
  EXPECT_NE(t.filename(), "frame.png");
}

}  // namespace
}  // namespace geomocap
