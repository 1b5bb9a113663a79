#include "geomocap/core/atomic_file.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <fstream>
#include <sstream>
#include <vector>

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


// A destination that is not a regular file is never replaced: renaming over a FIFO (or, as
// root, /dev/null) would replace the node itself.
TEST(AtomicFile, RefusesADestinationThatIsNotARegularFile) {
  const fs::path dir = test::MakeTempDir("atomic_node");
  const fs::path fifo = dir / "report.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  AtomicFile f;
  Status s = f.Open(fifo);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("it is a FIFO, not a regular file"), std::string::npos) << s.message();
  fs::create_directories(dir / "folder.bvh");
  s = f.Open(dir / "folder.bvh");
  EXPECT_NE(s.message().find("folder.bvh': Is a directory"), std::string::npos) << s.message();
  // Also when the node appears after the file was opened: the rename refuses it.
  ASSERT_TRUE(f.Open(dir / "late.csv").ok());
  f.Write("x\n");
  ASSERT_EQ(::mkfifo((dir / "late.csv").c_str(), 0600), 0);
  s = f.Commit();
  EXPECT_NE(s.message().find("it is a FIFO"), std::string::npos) << s.message();
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(CountFiles(dir), 3u);  // the two FIFOs and the folder: no temporary file
  fs::remove_all(dir);
}

TEST(AtomicFile, FinishThenCommit) {
  const fs::path dir = test::MakeTempDir("atomic_finish");
  AtomicFile f;
  ASSERT_TRUE(f.Open(dir / "a.txt").ok());
  f.Write("abc");
  ASSERT_TRUE(f.Finish().ok());
  EXPECT_FALSE(fs::exists(dir / "a.txt"));  // finished, not yet in place
  ASSERT_TRUE(f.Commit().ok());
  EXPECT_EQ(fs::file_size(dir / "a.txt"), 3u);
  EXPECT_EQ(CountFiles(dir), 1u);
  fs::remove_all(dir);
}

// What a SIGKILL leaves (a temporary file of a process that no longer runs) is swept; the
// temporary files of running processes, and files merely named alike, stay.
TEST(AtomicFile, RemoveStaleTemporariesSweepsOnlyDeadProcesses) {
  const fs::path dir = test::MakeTempDir("atomic_stale");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // dead and reaped: its pid names no process
  const std::string dead = std::to_string(child), alive = std::to_string(::getppid());
  for (const std::string& name : std::vector<std::string>{".clip.tmp-" + dead + "-0.bvh", ".a.b.tmp-" + dead + "-12", ".clip.tmp-" + alive + "-0.bvh",
                                 "clip.tmp-" + dead + "-0.bvh", std::string(".clip.tmp-x-0.bvh"), ".clip.tmp-" + dead + ".bvh"}) {
    std::ofstream(dir / name) << "x";
  }
  const auto removed = RemoveStaleTemporaries(dir);
  EXPECT_EQ(removed.size(), 2u);
  EXPECT_FALSE(fs::exists(dir / (".clip.tmp-" + dead + "-0.bvh")));
  EXPECT_FALSE(fs::exists(dir / (".a.b.tmp-" + dead + "-12")));
  EXPECT_EQ(CountFiles(dir), 4u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap
