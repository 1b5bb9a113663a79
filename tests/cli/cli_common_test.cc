// src/cli's shared pieces without the binary: OutputSet's checks and its all-or-none commit,
// the messages' cut, and the resume stamps' XXH64 against the published test vectors.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common.h"
#include "interrupt.h"
#include "geomocap/core/temporary_files.h"
#include "file_hash.h"
#include "output_set.h"
#include "support/test_paths.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

void Write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
std::string Read(const fs::path& p) {
  // By size, not through istreambuf_iterator (GCC 12 warns falsely of a null dereference there).
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  std::string s(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

TEST(OutputSet, CommitsEveryOutputTogether) {
  const fs::path dir = test::MakeTempDir("outputs_commit");
  OutputSet set;
  AtomicFile* a = set.AddFile(dir / "a.csv", "--out");
  ExternalOutput* b = set.AddExternal(dir / "b.bvh", "--bvh");
  ExternalOutput* unused = set.AddExternal(dir / "c.png", "--sheet");
  OutputFolder* folder = set.AddFolder(dir / "masks", "--masks");
  EXPECT_EQ(set.AddFile("", "--none"), nullptr);
  ASSERT_TRUE(set.Open().ok());
  a->Write("a\n");
  Write(b->temp, "b\n");
  b->written = true;
  Write(folder->path() / "m0.png", "m");
  folder->Added(folder->path() / "m0.png");
  EXPECT_FALSE(fs::exists(dir / "a.csv"));  // nothing in place before the commit
  ASSERT_TRUE(set.Commit().ok());
  EXPECT_EQ(Read(dir / "a.csv"), "a\n");
  EXPECT_EQ(Read(dir / "b.bvh"), "b\n");
  EXPECT_FALSE(fs::exists(dir / "c.png"));  // never written: neither it nor its temporary file
  (void)unused;
  EXPECT_TRUE(fs::exists(dir / "masks/m0.png"));
  EXPECT_EQ(test::CountFiles(dir), 3u);  // a.csv, b.bvh, masks
  fs::remove_all(dir);
}

TEST(OutputSet, AnAbandonedSetLeavesNothing) {
  const fs::path dir = test::MakeTempDir("outputs_abandon");
  Write(dir / "old.csv", "kept\n");
  {
    OutputSet set;
    AtomicFile* a = set.AddFile(dir / "old.csv", "--out");
    ExternalOutput* b = set.AddExternal(dir / "b.bvh", "--bvh");
    OutputFolder* folder = set.AddFolder(dir / "masks", "--masks");
    ASSERT_TRUE(set.Open().ok());
    a->Write("new\n");
    Write(b->temp, "b\n");
    b->written = true;
    Write(folder->path() / "m0.png", "m");
    folder->Added(folder->path() / "m0.png");
  }  // an interrupted run
  EXPECT_EQ(Read(dir / "old.csv"), "kept\n");
  EXPECT_EQ(test::CountFiles(dir), 1u);  // the folder it made is gone too
  fs::remove_all(dir);
}

// A full disk while the files are finished: none is renamed, not even those that were fine.
TEST(OutputSet, AWriteErrorLeavesNoOutputAtAll) {
  const fs::path dir = test::MakeTempDir("outputs_full");
  OutputSet set;
  AtomicFile* small = set.AddFile(dir / "small.csv", "--out");
  AtomicFile* big = set.AddFile(dir / "big.csv", "--big");
  ASSERT_TRUE(set.Open().ok());
  rlimit old_limit{};
  ::getrlimit(RLIMIT_FSIZE, &old_limit);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  const rlimit limit{4096, old_limit.rlim_max};
  ::setrlimit(RLIMIT_FSIZE, &limit);
  small->Write("x\n");
  big->Write(std::string(1 << 16, 'x'));
  const Status s = set.Commit();
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(s.message().find("big.csv': disk full or file too large"), std::string::npos) << s.message();
  EXPECT_EQ(test::CountFiles(dir), 0u);
  fs::remove_all(dir);
}

TEST(OutputSet, RefusesAnOutputThatIsAnInput) {
  const fs::path dir = test::MakeTempDir("outputs_input");
  Write(dir / "in.avi", "video");
  fs::create_hard_link(dir / "in.avi", dir / "hard.avi");
  fs::create_symlink(dir / "in.avi", dir / "soft.avi");
  for (const fs::path& out : {dir / "in.avi", dir / "hard.avi", dir / "soft.avi", dir / "." / "in.avi"}) {
    OutputSet set;
    set.AddInput(dir / "in.avi");
    set.AddInput(dir / "missing.avi");  // ignored
    set.AddFile(out, "--report");
    const Status s = set.Open();
    EXPECT_NE(s.message().find("--report '" + out.string() + "' is the input '" + (dir / "in.avi").string() + "' (the same file)"),
              std::string::npos)
        << s.message();
  }
  EXPECT_EQ(Read(dir / "in.avi"), "video");
  EXPECT_EQ(test::CountFiles(dir), 3u);
  fs::remove_all(dir);
}

TEST(OutputSet, RefusesTwoOutputsOnOneFile) {
  const fs::path dir = test::MakeTempDir("outputs_twice");
  fs::create_directories(dir / "sub");
  OutputSet set;
  set.AddFile(dir / "x.bvh", "-o");
  set.AddExternal(dir / "sub" / ".." / "x.bvh", "--report");
  const Status s = set.Open();
  EXPECT_NE(s.message().find("-o '" + (dir / "x.bvh").string() + "' and --report"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("are the same file"), std::string::npos) << s.message();
  EXPECT_EQ(test::CountFiles(dir), 1u);
  fs::remove_all(dir);
}

TEST(OutputSet, RefusesNodesAndBadFoldersBeforeAnything) {
  const fs::path dir = test::MakeTempDir("outputs_nodes");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  fs::create_symlink("/dev/null", dir / "null");
  fs::create_directories(dir / "folder.csv");
  Write(dir / "file", "x");
  const std::vector<std::pair<fs::path, std::string>> cases = {
      {dir / "fifo", "'" + (dir / "fifo").string() + "': it is a FIFO, not a regular file (refusing to replace it)"},
      {dir / "null", "it is a character device, not a regular file"},
      {dir / "folder.csv", "'" + (dir / "folder.csv").string() + "': Is a directory"},
      {dir / "missing" / "a.csv", "cannot create output file '" + (dir / "missing" / "a.csv").string() + "': No such file or directory"},
      {dir / "file" / "a.csv", "': Not a directory"},
  };
  for (const auto& [path, message] : cases) {
    OutputSet set;
    set.AddFile(dir / "first.csv", "--first");  // opened only once every output passed
    set.AddFile(path, "--out");
    const Status s = set.Open();
    EXPECT_NE(s.message().find(message), std::string::npos) << s.message();
  }
  OutputSet folder;
  folder.AddFolder(dir / "file", "--masks");
  EXPECT_NE(folder.Open().message().find("it exists and is not a folder"), std::string::npos);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(test::CountFiles(dir), 4u);  // fifo, null, folder.csv, file: no temporary file
  fs::remove_all(dir);
}

TEST(OutputSet, NamingDestinationHidesTheTemporaryName) {
  ExternalOutput out;
  out.path = "/x/clip.glb";
  out.temp = "/x/.clip.tmp-1-0.glb";
  const Status s = NamingDestination(IoError("cannot write '/x/.clip.tmp-1-0.glb': full"), out);
  EXPECT_EQ(s.message(), "cannot write '/x/clip.glb': full");
  EXPECT_EQ(s.code(), StatusCode::kIoError);
}

TEST(CutMessage, KeepsShortMessagesAndCutsLongOnesAtACharacter) {
  EXPECT_EQ(CutMessage("short"), "short");
  const std::string cut = CutMessage(std::string(5000, 'x'));
  EXPECT_EQ(cut.size(), kMaxMessageBytes + std::string(" ... (3000 more bytes)").size());
  EXPECT_TRUE(cut.ends_with(" ... (3000 more bytes)"));
  // "é" is two bytes: a cut between them backs up to the start of the character.
  EXPECT_EQ(CutMessage("a\xc3\xa9" "b", 2), "a ... (3 more bytes)");
}

// The xxHash reference's own sanity buffer and values (xxhsum's test vectors): a buffer of
// bytes from a multiplicative generator, hashed at several lengths and two seeds. The
// hand-written XXH64 this replaced gave the same values, so old resume stamps still match.
TEST(Xxh64, MatchesThePublishedTestVectors) {
  std::vector<unsigned char> buffer(2367);
  uint64_t generator = 2654435761U;
  for (unsigned char& c : buffer) {
    c = static_cast<unsigned char>(generator >> 56);
    generator *= 11400714785074694797ULL;
  }
  struct Vector {
    size_t length;
    uint64_t seed, expected;
  };
  const Vector vectors[] = {{0, 0, 0xEF46DB3751D8E999ULL},   {0, 2654435761U, 0xAC75FDA2929B17EFULL}, {1, 0, 0xE934A84ADB052768ULL},
                            {1, 2654435761U, 0x5014607643A9B4C3ULL}, {4, 0, 0x9136A0DCA57457EEULL},         {14, 0, 0x8282DCC4994E35C8ULL},
                            {14, 2654435761U, 0xC3BD6BF63DEB6DF0ULL}, {222, 0, 0xB641AE8CB691C174ULL},      {222, 2654435761U, 0x20CB8AB7AE10C14AULL}};
  for (const Vector& v : vectors) {
    Xxh64 whole(v.seed);
    whole.Update(buffer.data(), v.length);
    EXPECT_EQ(whole.Digest(), v.expected) << v.length << " bytes, seed " << v.seed;
    Xxh64 pieces(v.seed);  // streamed in uneven pieces: the same value
    for (size_t at = 0; at < v.length; at += 7) pieces.Update(buffer.data() + at, std::min<size_t>(7, v.length - at));
    EXPECT_EQ(pieces.Digest(), v.expected);
  }
  EXPECT_EQ(Hex64(0xEF46DB3751D8E999ULL), "ef46db3751d8e999");
}

TEST(Xxh64, HashFileReadsTheWholeFile) {
  const fs::path dir = test::MakeTempDir("xxh64_file");
  std::string bytes(9 << 20, '\0');  // more than the 4 MiB block
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 31 + 7);
  Write(dir / "v.bin", bytes);
  Xxh64 h;
  h.Update(bytes);
  auto file = HashFile(dir / "v.bin");
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_EQ(*file, h.Digest());
  EXPECT_FALSE(HashFile(dir / "missing.bin").ok());
  fs::remove_all(dir);
}

// A second SIGTERM kills at once (the user insists), and still leaves no temporary file: the
// handler removes every one this process made before the signal's default action.
TEST(Interrupt, ASecondSignalKillsAndLeavesNoTemporaryFile) {
  const fs::path dir = test::MakeTempDir("interrupt_twice");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InstallInterruptHandlers();
    OutputSet set;
    AtomicFile* a = set.AddFile(dir / "clip.bvh", "-o");
    ExternalOutput* b = set.AddExternal(dir / "clip.glb", "--glb");
    if (!set.Open().ok()) ::_exit(3);
    a->Write(std::string(1 << 20, 'x'));
    Write(b->temp, "half a GLB");
    std::raise(SIGTERM);  // the first: only the flag
    if (!Interrupted()) ::_exit(4);
    std::raise(SIGTERM);  // the second: dies here
    ::_exit(5);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_EQ(test::CountFiles(dir), 0u);  // neither output nor any temporary file
  fs::remove_all(dir);
}

// The table of temporary names never fills up with files that are gone.
TEST(Interrupt, TheTableOfTemporariesDropsFilesThatAreGone) {
  const fs::path dir = test::MakeTempDir("interrupt_table");
  for (size_t k = 0; k < 3 * kMaxRememberedTemporaries; ++k) {
    const fs::path temp = TemporaryPathFor(dir / "mask.png");  // named, never created
    (void)temp;
  }
  EXPECT_LE(RememberedTemporaryCount(), kMaxRememberedTemporaries);
  const fs::path live = TemporaryPathFor(dir / "clip.bvh");
  Write(live, "x");
  RemoveTemporariesNow();
  EXPECT_FALSE(fs::exists(live));  // a name handed out after the table was full is still recorded
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::cli
