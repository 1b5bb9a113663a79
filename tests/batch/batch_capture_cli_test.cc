// `geomocap batch capture` end to end: many videos captured in-process by worker threads, a
// corrupt one reported while the others go on, resuming by content hash, shards, Ctrl-C and
// SIGTERM, usage errors.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.h"
#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;

using test::RunCli;

fs::path Videos() { return BATCH_VIDEOS_DIR; }

void CopyVideo(const std::string& motion, const fs::path& to) {
  fs::copy_file(Videos() / motion / "front" / "video.avi", to, fs::copy_options::overwrite_existing);
}

void WriteRandomBytes(const fs::path& path, size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string bytes(n, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
  std::ofstream(path, std::ios::binary) << bytes;
}

// The status cell of clip `name` in the summary table ("" when the clip has no row).
std::string Status(const std::string& output, const std::string& name) {
  const std::string key = "\n| " + name + " | ";
  const size_t at = output.find(key);
  if (at == std::string::npos) return "";
  const size_t begin = at + key.size();
  return output.substr(begin, output.find(" | ", begin) - begin);
}

// The clip names of the table's rows, total line excluded.
std::set<std::string> Rows(const std::string& output) {
  std::set<std::string> names;
  for (size_t at = output.find("\n| "); at != std::string::npos; at = output.find("\n| ", at + 1)) {
    const size_t begin = at + 3;
    const std::string name = output.substr(begin, output.find(" | ", begin) - begin);
    if (name != "clip" && name != "---" && name.rfind("total", 0) != 0) names.insert(name);
  }
  return names;
}

// Temporary files (".STEM.tmp-PID-N.EXT") left in `dir`.
size_t HiddenFiles(const fs::path& dir) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string()[0] == '.' ? 1u : 0u;
  return n;
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void ExpectClip(const fs::path& out, const std::string& name, int frames) {
  const std::string bvh = ReadText(out / (name + ".bvh"));
  EXPECT_EQ(bvh.rfind("HIERARCHY", 0), 0u) << name;
  EXPECT_NE(bvh.find("Frames: " + std::to_string(frames)), std::string::npos) << name;
  EXPECT_GT(fs::file_size(out / (name + ".glb")), 1000u) << name;
  EXPECT_EQ(ReadText(out / (name + ".glb")).substr(0, 4), "glTF") << name;
  EXPECT_EQ(ReadJson(out / (name + ".report.json"))["frames"], frames) << name;
  const nlohmann::json stamp = ReadJson(out / (name + ".done"));
  ASSERT_TRUE(stamp.is_object()) << name;
  EXPECT_EQ(stamp["hash"].get<std::string>().size(), 16u) << name;
}

TEST(BatchCaptureCli, FolderCapturesTheGoodReportsTheBadAndResumes) {
  const fs::path dir = test::MakeTempDir("batch-folder");
  const fs::path in = dir / "takes", out = dir / "clips";
  fs::create_directories(in);
  CopyVideo("walk", in / "walk.avi");
  CopyVideo("wave", in / "wave.avi");
  CopyVideo("jumping_jacks", in / "jacks.AVI");
  WriteRandomBytes(in / "bad.avi", 20000, 1);
  std::ofstream(in / "notes.txt") << "not a video\n";
  const std::string args = "batch capture --folder " + in.string() + " --out " + out.string() + " --jobs 2";

  auto r = RunCli(args);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(Rows(r.output), (std::set<std::string>{"bad", "jacks", "walk", "wave"})) << r.output;
  EXPECT_EQ(Status(r.output, "bad"), "FAILED: video '" + (in / "bad.avi").string() +
                                         "': cannot be opened (not a video, or its codec is missing)")
      << r.output;
  for (const char* name : {"walk", "wave", "jacks"}) {
    EXPECT_EQ(Status(r.output, name), "done") << r.output;
    ExpectClip(out, name, 30);
  }
  EXPECT_NE(r.output.find("| total (4) | 3 done, 0 skipped, 1 FAILED | 90 |"), std::string::npos) << r.output;
  // The failed clip leaves its log only; no temporary file anywhere.
  EXPECT_TRUE(fs::is_regular_file(out / "bad.log"));
  EXPECT_NE(ReadText(out / "bad.log").find("cannot be opened"), std::string::npos);
  for (const char* ext : {".bvh", ".glb", ".report.json", ".done"}) EXPECT_FALSE(fs::exists(out / ("bad" + std::string(ext)))) << ext;
  EXPECT_EQ(HiddenFiles(out), 0u);

  // Again: the three done are skipped (their files untouched), the bad one fails again.
  const auto walk_time = fs::last_write_time(out / "walk.bvh");
  const auto walk_log_time = fs::last_write_time(out / "walk.log");
  r = RunCli(args);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  for (const char* name : {"walk", "wave", "jacks"}) EXPECT_EQ(Status(r.output, name), "skipped") << r.output;
  EXPECT_EQ(Status(r.output, "bad").rfind("FAILED: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("| walk | skipped | 30 | - |"), std::string::npos) << r.output;  // figures from the report
  EXPECT_EQ(fs::last_write_time(out / "walk.bvh"), walk_time);
  EXPECT_EQ(fs::last_write_time(out / "walk.log"), walk_log_time);

  // New bytes in one video rerun that clip only; a touch alone does not (the hash is of content).
  CopyVideo("walk", in / "wave.avi");
  fs::last_write_time(in / "jacks.AVI", fs::file_time_type::clock::now());
  fs::remove(in / "bad.avi");
  r = RunCli(args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Status(r.output, "wave"), "done") << r.output;
  EXPECT_EQ(Status(r.output, "walk"), "skipped") << r.output;
  EXPECT_EQ(Status(r.output, "jacks"), "skipped") << r.output;
  EXPECT_EQ(Status(r.output, "bad"), "");
  EXPECT_EQ(ReadJson(out / "wave.done")["inputs"]["front"]["xxh64"], ReadJson(out / "walk.done")["inputs"]["front"]["xxh64"]);

  // Other capture options rerun everything, and are what the stamp records.
  r = RunCli(args + " --quiet -- --height 1.6 --smooth low");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"walk", "wave", "jacks"}) EXPECT_EQ(Status(r.output, name), "done") << r.output;
  EXPECT_EQ(ReadJson(out / "walk.done")["options"], (nlohmann::json{"--height", "1.6", "--smooth", "low"}));
  EXPECT_EQ(r.output.find("[1/3"), std::string::npos) << "--quiet prints no per-clip line: " << r.output;
  EXPECT_EQ(HiddenFiles(out), 0u);
  fs::remove_all(dir);
}

TEST(BatchCaptureCli, ManifestShardsCoverEveryClipOnceAndMissingFilesAreReported) {
  const fs::path dir = test::MakeTempDir("batch-manifest");
  const fs::path in = dir / "takes", out = dir / "clips";
  fs::create_directories(in / "sub");
  CopyVideo("walk", in / "sub" / "walk.avi");
  CopyVideo("wave", in / "wave.avi");
  fs::copy_file(Videos() / "walk" / "front" / "background.png", in / "sub" / "plate.png");
  WriteRandomBytes(in / "bad.avi", 5000, 2);
  // Names sorted: a b c d e -> shard 0/2 takes a c e, shard 1/2 takes b d.
  std::ofstream(in / "clips.tsv") << "# name\tfront\tside\toptions\n"
                                  << "c\twave.avi\n"
                                  << "\n"
                                  << "a\tsub/walk.avi\t-\t--background sub/plate.png --height 1.6\n"
                                  << "b\tmissing.avi\n"
                                  << "e\tbad.avi\n"
                                  << "d\twave.avi\tno_side.avi\n";
  const std::string args = "batch capture --manifest " + (in / "clips.tsv").string() + " --out " + out.string() + " -j 2";

  const auto r0 = RunCli(args + " --shard 0/2 -- --height 1.9");
  const auto r1 = RunCli(args + " --shard 1/2 -- --height 1.9");
  EXPECT_EQ(Rows(r0.output), (std::set<std::string>{"a", "c", "e"})) << r0.output;
  EXPECT_EQ(Rows(r1.output), (std::set<std::string>{"b", "d"})) << r1.output;
  EXPECT_EQ(r0.exit_code, 1) << r0.output;  // e is corrupt
  EXPECT_EQ(r1.exit_code, 1) << r1.output;  // b and d name missing files
  EXPECT_EQ(Status(r0.output, "a"), "done") << r0.output;
  EXPECT_EQ(Status(r0.output, "c"), "done") << r0.output;
  EXPECT_EQ(Status(r0.output, "e").rfind("FAILED: video '", 0), 0u) << r0.output;
  EXPECT_EQ(Status(r1.output, "b"), "FAILED: video '" + (in / "missing.avi").string() + "' not found (manifest '" +
                                        (in / "clips.tsv").string() + "' line 5)")
      << r1.output;
  EXPECT_NE(Status(r1.output, "d").find("no_side.avi' not found"), std::string::npos) << r1.output;
  ExpectClip(out, "a", 30);
  ExpectClip(out, "c", 30);
  // The line's own options win over the shared ones; its plate is found beside the manifest
  // and its bytes are part of the stamp.
  const nlohmann::json a = ReadJson(out / "a.done");
  EXPECT_EQ(a["options"], (nlohmann::json{"--background", (in / "sub" / "plate.png").string(), "--height", "1.6"}));
  EXPECT_EQ(a["option_files"].size(), 1u);
  EXPECT_EQ(ReadJson(out / "c.done")["options"], (nlohmann::json{"--height", "1.9"}));
  EXPECT_NE(ReadText(out / "a.log").find("--background " + (in / "sub" / "plate.png").string()), std::string::npos);

  // A changed plate reruns the clip that uses it.
  CopyVideo("walk", in / "bad.avi");
  std::ofstream(in / "sub" / "plate.png", std::ios::app) << "x";  // still a readable PNG
  const auto again = RunCli(args + " --shard 0/2 -- --height 1.9");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(Status(again.output, "a"), "done") << again.output;
  EXPECT_EQ(Status(again.output, "c"), "skipped") << again.output;
  EXPECT_EQ(Status(again.output, "e"), "done") << again.output;

  // --force redoes what is done.
  const auto forced = RunCli(args + " --shard 0/2 --force -q -- --height 1.9");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(forced.output.find("| total (3) | 3 done, 0 skipped, 0 FAILED |"), std::string::npos) << forced.output;
  fs::remove_all(dir);
}

TEST(BatchCaptureCli, BadManifestsAreNamed) {
  const fs::path dir = test::MakeTempDir("batch-bad-manifest");
  const std::pair<std::string, std::string> cases[] = {
      {"a\twalk.avi\n  \nonly_a_name\n", "line 3: expected name <TAB> front_video"},
      {"a\twalk.avi\n.hidden\twalk.avi\n", "line 2: clip name '.hidden'"},
      {"a\twalk.avi\nb\tx.avi\t-\t--height 1.6\na\twave.avi\n", "clip name 'a' used twice"},
      {"a\twalk.avi\t-\t--glb x.glb\n", "line 1: capture option --glb: set by batch capture itself"},
      {"a\twalk.avi\t-\tstray\n", "line 1: capture options: 'stray' is not an option"},
  };
  for (const auto& [text, expected] : cases) {
    std::ofstream(dir / "m.tsv") << text;
    const auto r = RunCli("batch capture --manifest " + (dir / "m.tsv").string() + " --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 1) << text << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << text << r.output;
  }
  const auto r = RunCli("batch capture --manifest " + (dir / "none.tsv").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("none.tsv': cannot open"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(BatchCaptureCli, UsageErrorsExitTwoAndTouchNothing) {
  const fs::path dir = test::MakeTempDir("batch-usage");
  fs::create_directories(dir / "takes");
  const std::string folder = " --folder " + (dir / "takes").string() + " --out " + (dir / "out").string();
  for (const char* shard : {"2/2", "0/0", "-1/2", "1", "a/b", "0/2/3", "/2", "1/", " 0/2"}) {
    const auto r = RunCli("batch capture" + folder + " --shard '" + shard + "'");
    EXPECT_EQ(r.exit_code, 2) << shard << ": " << r.output;
    EXPECT_NE(r.output.find("--shard"), std::string::npos) << shard << ": " << r.output;
  }
  const std::pair<std::string, std::string> cases[] = {
      {"batch capture --out " + (dir / "out").string(), "either --manifest FILE or --folder DIR"},
      {"batch capture --manifest m.tsv" + folder, "either --manifest FILE or --folder DIR"},
      {"batch capture" + folder + " -- --target unity -o x.bvh", "capture option -o: set by batch capture itself"},
      {"batch capture" + folder + " -- --side s.avi", "capture option --side"},
      {"batch capture" + folder + " -- unity", "'unity' is not an option"},
      {"batch capture" + folder + " --jobs -1", "--jobs"},
      {"batch capture --folder " + (dir / "takes").string(), "--out is required"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  // An empty folder is no error: nothing to do.
  const auto r = RunCli("batch capture" + folder);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| total (0) |"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// Starts geomocap with `args` (stdout and stderr to `log`) and returns its pid.
pid_t Spawn(const std::string& args, const fs::path& log) {
  const std::string command = "exec " + std::string(GEOMOCAP_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = -1;
  if (::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) return -1;
  return pid;
}

// The child processes of `pid`, whichever of its threads started them.
std::vector<pid_t> Children(pid_t pid) {
  std::vector<pid_t> children;
  std::error_code ec;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream in(task.path() / "children");
    for (pid_t child = 0; in >> child;) children.push_back(child);
  }
  return children;
}

// Ctrl-C on a terminal (SIGINT) and a cluster's SIGTERM before its time limit both stop the
// captures between frames, in-process: the two running clips are interrupted and leave their logs
// only, the third never starts, and the batch exits 130.
TEST(BatchCaptureCli, InterruptStopsTheCapturesAndLeavesNoPartialOutput) {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal_number == SIGINT ? "SIGINT" : "SIGTERM");
    const fs::path dir = test::MakeTempDir("batch-interrupt");
    const fs::path in = dir / "takes", out = dir / "clips";
    fs::create_directories(in);
    for (const char* name : {"a", "b", "c"}) CopyVideo("long", in / (std::string(name) + ".avi"));
    const pid_t pid = Spawn("batch capture --folder " + in.string() + " --out " + out.string() + " --jobs 2", dir / "run.txt");
    ASSERT_GT(pid, 0);
    // Once both captures have begun (their temporary outputs exist), interrupt.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while ((!fs::exists(out) || HiddenFiles(out) < 6) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_GE(HiddenFiles(out), 6u) << "the captures did not start";
    EXPECT_TRUE(Children(pid).empty()) << "the captures run in-process";
    ::kill(pid, signal_number);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    const std::string output = ReadText(dir / "run.txt");
    ASSERT_TRUE(WIFEXITED(status)) << output;
    EXPECT_EQ(WEXITSTATUS(status), 130) << output;
    EXPECT_EQ(Status(output, "a"), "interrupted") << output;
    EXPECT_EQ(Status(output, "b"), "interrupted") << output;
    EXPECT_EQ(Status(output, "c"), "not started") << output;
    EXPECT_NE(ReadText(out / "a.log").find("interrupted after"), std::string::npos) << ReadText(out / "a.log");
    // Only the two logs: no clip, no stamp, no temporary file.
    std::set<std::string> left;
    for (const auto& e : fs::directory_iterator(out)) left.insert(e.path().filename().string());
    EXPECT_EQ(left, (std::set<std::string>{"a.log", "b.log"})) << output;
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace geomocap
