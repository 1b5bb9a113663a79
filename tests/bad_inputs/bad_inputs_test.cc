// The bad-input catalogue (docs/ROBUSTNESS.md): broken files fed to the geomocap command line.
// Each row is one case: the inputs it makes, the command line, the exit code, the words the
// message must hold (the file, frame or field, and what is wrong), and the folders that must
// hold no new file afterwards (no partial output, no temporary file). Every row runs the real
// binary in a child process, so a crash, a hang or a sanitizer report fails the row.
//
// The inputs start from a short walk that `geomocap synth` renders once into this build folder
// (30 frames, 320x240, one view); everything else is made by the rows themselves.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "support/test_paths.h"

namespace geomocap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Running the binary.

struct RunOptions {
  long file_size_limit = 0;  // bytes: the child's RLIMIT_FSIZE (a full disk); 0: none
  int signal = 0;            // sent once `signal_dir` holds `signal_entries` new entries
  fs::path signal_dir;
  size_t signal_entries = 1;
  int signal_delay_ms = 0;  // and this long after, so that frames are under way
  int timeout_s = 100;
};

struct RunResult {
  int exit_code = -1;   // -1 unless it exited
  int term_signal = 0;  // the signal that killed it (a crash), 0 if it exited
  bool timed_out = false;
  bool signal_sent = false;
  double exit_after_signal_s = -1;  // from the signal to the exit, when one was sent
  std::string output;  // stdout and stderr together
};

std::set<std::string> Entries(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.insert(e.path().filename().string());
  return names;
}

RunResult RunGeomocap(const std::vector<std::string>& args, const RunOptions& o = {}) {
  RunResult r;
  std::vector<std::string> all = {GEOMOCAP_CLI};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const size_t entries_before = o.signal != 0 ? Entries(o.signal_dir).size() : 0;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    r.output = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec.
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, 0);
    // Default dispositions, so that what is tested is the binary's own handling (SIGXFSZ
    // above all: by default it kills the process at the size limit).
    for (int s : {SIGINT, SIGTERM, SIGXFSZ, SIGPIPE}) ::signal(s, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (o.file_size_limit > 0) {
      const rlimit limit{static_cast<rlim_t>(o.file_size_limit), static_cast<rlim_t>(o.file_size_limit)};
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(125);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  if (pid < 0) {
    ::close(fds[0]);
    r.output = std::string("fork: ") + std::strerror(errno);
    return r;
  }
  std::thread reader([&r, fd = fds[0]] {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        r.output.append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        break;
      }
    }
    ::close(fd);
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(o.timeout_s);
  int status = 0;
  std::chrono::steady_clock::time_point started_writing{}, signalled{};
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) {
      if (r.signal_sent) r.exit_after_signal_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
      break;
    }
    if (o.signal != 0 && !r.signal_sent) {
      const auto now = std::chrono::steady_clock::now();
      if (started_writing == std::chrono::steady_clock::time_point{} && Entries(o.signal_dir).size() >= entries_before + o.signal_entries) {
        started_writing = now;
      }
      if (started_writing != std::chrono::steady_clock::time_point{} && now - started_writing >= std::chrono::milliseconds(o.signal_delay_ms)) {
        ::kill(pid, o.signal);
        r.signal_sent = true;
        signalled = std::chrono::steady_clock::now();
      }
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  reader.join();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  return r;
}

// ---------------------------------------------------------------------------------------------
// The rendered walk every input starts from: made by the first test process that needs it,
// renamed into place so that parallel ctest processes share one.

fs::path Sequence() {
  static const fs::path dir = [] {
    const fs::path done = fs::path(BAD_INPUTS_WORK_DIR) / "sequence";
    std::error_code ec;
    if (fs::is_regular_file(done / "front/video.avi", ec)) return done;
    const fs::path temp = fs::path(BAD_INPUTS_WORK_DIR) / ("sequence.tmp-" + std::to_string(::getpid()));
    fs::remove_all(temp, ec);
    const RunResult r = RunGeomocap({"synth", "-q", "--motion", "walk", "--view", "front", "--size", "320x240", "--frames", "30",
                                     "--rgb", "--video", "--out", temp.string()});
    if (r.exit_code != 0) {
      ADD_FAILURE() << "rendering the walk failed: " << r.output;
      fs::remove_all(temp, ec);
      return fs::path();
    }
    fs::rename(temp, done, ec);
    if (ec) fs::remove_all(temp, ec);  // another process was first
    return done;
  }();
  return dir;
}

constexpr int kWalkFrames = 30;
// The large rig of the interruption rows: the vitruvian rig (22 joints) and a chain of this many
// more, the most the IK poses (ik::Solver::kMaxJoints, 128), whose frames take seconds.
constexpr int kLargeRigExtraJoints = 106;

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  std::string bytes(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

void WriteBytes(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

json ReadJson(const fs::path& p) { return json::parse(ReadBytes(p)); }

// ---------------------------------------------------------------------------------------------
// The rows.

struct Dirs {
  fs::path in;   // the row's inputs
  fs::path out;  // the row's output folder (exists, empty)
  fs::path seq;  // the rendered walk
};

struct Case {
  std::string id{};     // the test's name
  std::string command{};  // the CLI command the case concerns (for the catalogue)
  // Writes the inputs into dirs.in; returns why the row cannot run here ("" to run it).
  std::function<std::string(const Dirs&)> make{};
  std::vector<std::string> args{};  // {in} {out} {seq} {src} are replaced
  int exit_code = 1;
  std::vector<std::string> messages{};  // each must appear in the output ({in} ... replaced)
  std::vector<std::string> check_dirs = {"{out}"};  // must hold no new entry afterwards, but:
  std::vector<std::string> logs{};    // names in a check folder that may appear: logs, not outputs
  std::vector<std::string> outputs{}; // names a row that succeeds (exit 0) must leave, complete
  long file_size_limit = 0;
  int signal = 0;  // sent when the first `signal_entries` temporary outputs exist in {out}
  size_t signal_entries = 1;
  int signal_delay_ms = 0;
  double max_exit_after_signal_s = 0;  // > 0: the run must end this soon after its signal
  size_t max_output_bytes = 0;         // > 0: what it prints (stdout and stderr) stays this short
  // Checked after the run: "" when the inputs and what the row protects are as they must be,
  // else what is wrong (an input overwritten, a node replaced, a stale file still there).
  std::function<std::string(const Dirs&)> verify{};
  std::function<void(const Dirs&)> cleanup{};
  // Set while the reader the row concerns (owned elsewhere) still fails it: the row is skipped
  // with this message, which names the fix it waits for.
  std::string pending{};
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.id; }

std::string Expand(std::string s, const Dirs& d) {
  const std::pair<std::string, std::string> subs[] = {
      {"{in}", d.in.string()}, {"{out}", d.out.string()}, {"{seq}", d.seq.string()}, {"{src}", test::SourceDir().string()}};
  for (const auto& [key, value] : subs) {
    for (size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size())) s.replace(at, key.size(), value);
  }
  return s;
}

// Inputs -------------------------------------------------------------------------------------

const std::vector<std::string> kCaptureOut = {"-o", "{out}/clip.bvh", "--glb", "{out}/clip.glb", "--report", "{out}/report.json"};

std::vector<std::string> Capture(const std::string& input, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"capture", "-q", input, "--background", "{seq}/front/background.png"};
  a.insert(a.end(), extra.begin(), extra.end());
  if (std::find(extra.begin(), extra.end(), "-o") == extra.end()) a.insert(a.end(), kCaptureOut.begin(), kCaptureOut.end());
  return a;
}

std::vector<std::string> Features(const std::string& masks, const std::string& out = "{out}/candidates.csv") {
  return {"features", "-q", "--masks", masks, "--out", out};
}

// The walk's video with `edit` applied to its bytes.
std::function<std::string(const Dirs&)> EditedVideo(const std::string& name, std::function<void(std::string*)> edit) {
  return [name, edit](const Dirs& d) {
    std::string bytes = ReadBytes(d.seq / "front/video.avi");
    edit(&bytes);
    WriteBytes(d.in / name, bytes);
    return std::string();
  };
}

// The AVI header: everything before the 'movi' list, where the frames start.
size_t AviHeaderEnd(const std::string& bytes) {
  const size_t movi = bytes.find("movi");
  return movi == std::string::npos ? 0 : movi;
}

// Masks written as PNG files mask_00000.png ... into dirs.in/masks.
std::function<std::string(const Dirs&)> Masks(std::function<std::vector<cv::Mat>()> make) {
  return [make](const Dirs& d) {
    fs::create_directories(d.in / "masks");
    const std::vector<cv::Mat> masks = make();
    char name[64];
    for (size_t k = 0; k < masks.size(); ++k) {
      std::snprintf(name, sizeof name, "mask_%05zu.png", k);
      cv::imwrite((d.in / "masks" / name).string(), masks[k]);
    }
    return std::string();
  };
}

// A person-shaped blob (head, trunk, legs) filling most of a `size` image.
cv::Mat Person(cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  const int w = size.width, h = size.height;
  cv::circle(m, {w / 2, h / 8}, h / 14, 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(w / 2 - w / 20, h / 5, w / 10, h * 3 / 8), 255, cv::FILLED);
  cv::line(m, {w / 2, h * 11 / 20}, {w / 2 - w / 12, h * 9 / 10}, 255, std::max(1, w / 60));
  cv::line(m, {w / 2, h * 11 / 20}, {w / 2 + w / 12, h * 9 / 10}, 255, std::max(1, w / 60));
  cv::line(m, {w / 2, h / 4}, {w / 2 - w / 6, h / 3}, 255, std::max(1, w / 80));
  cv::line(m, {w / 2, h / 4}, {w / 2 + w / 6, h / 3}, 255, std::max(1, w / 80));
  return m;
}

// rigs/vitruvian.json (or its bone map, or a profile) with `edit` applied, as text, to
// dirs.in/name. `edit` may put a marker number that `text_edit` then rewrites (JSON cannot say NaN).
std::function<std::string(const Dirs&)> EditedJson(const std::string& from, const std::string& name, std::function<void(json*)> edit,
                                                   std::function<void(std::string*)> text_edit = nullptr) {
  return [from, name, edit, text_edit](const Dirs& d) {
    json doc = ReadJson(test::SourceDir() / from);
    edit(&doc);
    std::string text = doc.dump(2);
    if (text_edit) text_edit(&text);
    WriteBytes(d.in / name, text);
    return std::string();
  };
}

void ReplaceFirst(std::string* s, const std::string& what, const std::string& with) {
  const size_t at = s->find(what);
  ASSERT_NE(at, std::string::npos) << what;
  s->replace(at, what.size(), with);
}

// tests/data/bvh/cmu_131_01_first6.bvh with `edit` applied to its text.
constexpr const char* kCmuBvh = "tests/data/bvh/cmu_131_01_first6.bvh";
std::function<std::string(const Dirs&)> EditedBvh(const std::string& name, std::function<void(std::string*)> edit) {
  return [name, edit](const Dirs& d) {
    std::string text = ReadBytes(test::SourceDir() / kCmuBvh);
    edit(&text);
    WriteBytes(d.in / name, text);
    return std::string();
  };
}

// Replaces the `value`-th number (0-based) of the `frame`-th motion line with `with`.
void SetMotionValue(std::string* bvh, int frame, int value, const std::string& with) {
  size_t at = bvh->find("Frame Time:");
  ASSERT_NE(at, std::string::npos);
  at = bvh->find('\n', at) + 1;
  for (int f = 0; f < frame; ++f) at = bvh->find('\n', at) + 1;
  for (int v = 0; v < value; ++v) {
    at = bvh->find_first_not_of(" \t", at);
    at = bvh->find_first_of(" \t", at);
  }
  at = bvh->find_first_not_of(" \t", at);
  const size_t end = bvh->find_first_of(" \t\r\n", at);
  bvh->replace(at, end - at, with);
}

// Long inputs for the interruption rows: `n` frames (or masks) as links to the walk's.
std::function<std::string(const Dirs&)> LongSequence(const std::string& sub, const std::string& prefix, int n) {
  return [sub, prefix, n](const Dirs& d) {
    fs::create_directories(d.in / "long");
    char from[64], to[64];
    for (int k = 0; k < n; ++k) {
      std::snprintf(from, sizeof from, "%s_%05d.png", prefix.c_str(), k % kWalkFrames);
      std::snprintf(to, sizeof to, "%s_%05d.png", prefix.c_str(), k);
      fs::create_symlink(d.seq / "front" / sub / from, d.in / "long" / to);
    }
    return std::string();
  };
}

// A long video (the walk played `repeats` times) at dirs.in/takes/NAME.avi.
std::function<std::string(const Dirs&)> LongVideo(const std::string& name, int repeats) {
  return [name, repeats](const Dirs& d) {
    fs::create_directories(d.in / "takes");
    cv::VideoWriter writer((d.in / "takes" / name).string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                           cv::Size(320, 240));
    if (!writer.isOpened()) return std::string("OpenCV cannot write an MJPG AVI here");
    char frame[64];
    for (int r = 0; r < repeats; ++r) {
      for (int k = 0; k < kWalkFrames; ++k) {
        std::snprintf(frame, sizeof frame, "frame_%05d.png", k);
        writer.write(cv::imread((d.seq / "front/frames" / frame).string(), cv::IMREAD_COLOR));
      }
    }
    return std::string();
  };
}

bool IsRoot() { return ::geteuid() == 0; }

// A tmpfs of `kb` KiB at dirs.in/small (root only, and only where mounting is allowed).
std::string MountSmallTmpfs(const Dirs& d, int kb) {
  if (!IsRoot()) return "not root: mounting a small tmpfs needs root (the RLIMIT_FSIZE row covers a full disk)";
  fs::create_directories(d.in / "small");
  const std::string opts = "size=" + std::to_string(kb) + "k";
  if (::mount("tmpfs", (d.in / "small").c_str(), "tmpfs", 0, opts.c_str()) != 0) {
    return std::string("mount -t tmpfs is not permitted here (") + std::strerror(errno) +
           "), e.g. in a container without CAP_SYS_ADMIN; the RLIMIT_FSIZE row covers a full disk";
  }
  return "";
}

// The walk's video copied to dirs.in/NAME (an input the row may try to overwrite).
std::function<std::string(const Dirs&)> CopiedVideo(const std::string& name) {
  return EditedVideo(name, [](std::string*) {});
}

// "" when dirs.in/NAME still holds the walk's video byte for byte.
std::function<std::string(const Dirs&)> VideoUntouched(const std::string& name) {
  return [name](const Dirs& d) {
    return ReadBytes(d.in / name) == ReadBytes(d.seq / "front/video.avi") ? std::string() : "'" + name + "' was overwritten";
  };
}

// "" when `path` (expanded) is still the kind of node `want` says (S_IFIFO, S_IFCHR).
std::function<std::string(const Dirs&)> StillA(const std::string& path, mode_t want) {
  return [path, want](const Dirs& d) {
    struct stat st {};
    const std::string p = Expand(path, d);
    if (::lstat(p.c_str(), &st) != 0) return p + " is gone";
    return (st.st_mode & S_IFMT) == want ? std::string() : p + " was replaced by another kind of file";
  };
}

// A rig JSON of `joints` joints: the vitruvian rig, then a chain of `extra` more below its head
// (depth grows with each), each a centimetre long, free to turn.
std::function<std::string(const Dirs&)> BigRig(int extra, bool chain = true) {
  return [extra, chain](const Dirs& d) {
    json rig = ReadJson(test::SourceDir() / "rigs/vitruvian.json");
    std::string parent = "head";
    for (int k = 0; k < extra; ++k) {
      const std::string name = "extra_" + std::to_string(k);
      rig["joints"].push_back({{"name", name}, {"parent", parent}, {"offset", {0.0, 0.01, 0.0}}, {"rotation_order", "ZXY"}});
      if (chain) parent = name;
    }
    WriteBytes(d.in / "rig.json", rig.dump());
    return std::string();
  };
}

// A skeleton of `joints` nodes for a glTF (a skin over a flat tree) or a Collada scene.
std::string ManyJointsGltf(int joints) {
  json doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}};
  json nodes = json::array(), children = json::array(), skin = json::array();
  for (int k = 1; k <= joints; ++k) {
    nodes.push_back({{"name", "j" + std::to_string(k)}, {"translation", {0.0, 0.01, 0.0}}});
    children.push_back(k);
  }
  json root = {{"name", "root"}, {"children", children}};
  nodes.insert(nodes.begin(), root);
  for (int k = 0; k <= joints; ++k) skin.push_back(k);
  doc["nodes"] = nodes;
  doc["skins"] = {{{"joints", skin}}};
  return doc.dump();
}

std::string ManyJointsCollada(int joints, bool nested) {
  std::string nodes;
  for (int k = 0; k < joints; ++k) {
    nodes += "<node id=\"j" + std::to_string(k) + "\" name=\"j" + std::to_string(k) + "\" sid=\"j" + std::to_string(k) +
             "\" type=\"JOINT\"><translate>0 0.01 0</translate>";
    if (!nested) nodes += "</node>";
  }
  if (nested) {
    for (int k = 0; k < joints; ++k) nodes += "</node>";
  }
  // An animation of the first joint, so that the scene is read as a skeleton.
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
<library_animations><animation id="a"><source id="t"><float_array id="ta" count="2">0 1</float_array>
<technique_common><accessor source="#ta" count="2"><param name="TIME" type="float"/></accessor></technique_common></source>
<source id="v"><float_array id="va" count="2">0 1</float_array>
<technique_common><accessor source="#va" count="2"><param name="X" type="float"/></accessor></technique_common></source>
<sampler id="s"><input semantic="INPUT" source="#t"/><input semantic="OUTPUT" source="#v"/></sampler>
<channel source="#s" target="j0/translate.X"/></animation></library_animations>
<library_visual_scenes><visual_scene id="scene"><node id="top" name="top">)" +
         nodes + R"(</node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#scene"/></scene></COLLADA>
)";
}

// A skinned avatar of our rig (track3d on the bundled masks), for the retargeting rows: a GLB,
// or a .gltf with its .bin.
std::string MakeAvatar(const Dirs& d, const std::string& name) {
  const RunResult r = RunGeomocap({"track3d", "-q", "--front", (test::SourceDir() / "examples/sample_masks/masks").string(), "--out",
                                   (d.in / "points.csv").string(), "--glb", (d.in / name).string(), "--fps", "8"});
  fs::remove(d.in / "points.csv");
  if (r.exit_code != 0) ADD_FAILURE() << "track3d could not make the avatar: " << r.output;
  return r.exit_code == 0 ? std::string() : "track3d could not make the avatar";
}

std::vector<Case> Cases() {
  std::vector<Case> c;
  const std::string video = "{seq}/front/video.avi";

  // Videos ------------------------------------------------------------------------------------
  c.push_back({.id = "video_truncated_in_header",
               .command = "capture",
               .make = EditedVideo("truncated.avi", [](std::string* b) { b->resize(std::min<size_t>(b->size(), 200)); }),
               .args = Capture("{in}/truncated.avi"),
               .messages = {"{in}/truncated.avi", "cannot be opened"}});
  // Cut in the middle of its frames: the frames before the cut are captured, and the warning
  // (printed even with -q, and in the report) names the file and where decoding stopped.
  c.push_back({.id = "video_truncated_mid_stream",
               .command = "capture",
               .make = EditedVideo("truncated.avi", [](std::string* b) { b->resize(AviHeaderEnd(*b) + (b->size() - AviHeaderEnd(*b)) / 2); }),
               .args = Capture("{in}/truncated.avi"),
               .exit_code = 0,
               .messages = {"warning: video '{in}/truncated.avi': decoding stopped at frame", "of the 30 its container announces"},
               .outputs = {"clip.bvh", "clip.glb", "report.json"}});
  c.push_back({.id = "video_bytes_overwritten",
               .command = "capture",
               .make = EditedVideo("corrupt.avi",
                                   [](std::string* b) {
                                     for (size_t i = 64; i < b->size(); ++i) (*b)[i] = static_cast<char>((i * 7919) & 0xff);
                                   }),
               .args = Capture("{in}/corrupt.avi"),
               .messages = {"{in}/corrupt.avi"}});
  c.push_back({.id = "video_codec_missing",
               .command = "capture",
               .make = EditedVideo("bogus_codec.avi",
                                   [](std::string* b) {
                                     // Every FourCC of the stream's headers (strh handler, strf compression) becomes one
                                     // no decoder knows.
                                     const size_t end = AviHeaderEnd(*b);
                                     for (const char* code : {"FFV1", "ffv1", "MJPG", "mjpg"}) {
                                       for (size_t at = b->find(code); at != std::string::npos && at < end; at = b->find(code, at + 4)) {
                                         b->replace(at, 4, "GMQ9");
                                       }
                                     }
                                   }),
               .args = Capture("{in}/bogus_codec.avi"),
               .messages = {"{in}/bogus_codec.avi", "codec is missing"}});
  c.push_back({.id = "video_zero_frames",
               .command = "capture",
               .make =
                   [](const Dirs& d) {
                     cv::VideoWriter w((d.in / "empty.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                                       cv::Size(320, 240));
                     if (!w.isOpened()) return std::string("OpenCV cannot write an MJPG AVI here");
                     w.release();
                     return std::string();
                   },
               .args = Capture("{in}/empty.avi"),
               .messages = {"{in}/empty.avi"}});
  c.push_back({.id = "video_zero_bytes",
               .command = "capture",
               .make = EditedVideo("zero.mp4", [](std::string* b) { b->clear(); }),
               .args = Capture("{in}/zero.mp4"),
               .messages = {"{in}/zero.mp4", "cannot be opened"}});
  c.push_back({.id = "video_truncated_segment",
               .command = "segment",
               .make = EditedVideo("truncated.avi", [](std::string* b) { b->resize(std::min<size_t>(b->size(), 200)); }),
               .args = {"segment", "-q", "--input", "{in}/truncated.avi", "--out", "{out}/masks.avi"},
               .messages = {"{in}/truncated.avi", "cannot be opened"}});

  // Masks (features, the extract stage; label and track read masks the same way) ---------------
  c.push_back({.id = "masks_all_black",
               .command = "features",
               .make = Masks([] { return std::vector<cv::Mat>(3, cv::Mat::zeros(240, 320, CV_8UC1)); }),
               .args = Features("{in}/masks"),
               .messages = {"{in}/masks", "no silhouette"}});
  c.push_back({.id = "masks_all_white",
               .command = "features",
               .make = Masks([] { return std::vector<cv::Mat>(3, cv::Mat(240, 320, CV_8UC1, cv::Scalar(255))); }),
               .args = Features("{in}/masks"),
               .messages = {"{in}/masks/mask_00000.png", "every pixel is person"}});
  c.push_back({.id = "masks_one_pixel",
               .command = "features",
               .make = Masks([] { return std::vector<cv::Mat>(2, cv::Mat(1, 1, CV_8UC1, cv::Scalar(255))); }),
               .args = Features("{in}/masks"),
               .messages = {"{in}/masks/mask_00000.png", "1x1 pixels is too small"}});
  c.push_back({.id = "masks_8k",
               .command = "features",
               .make = Masks([] { return std::vector<cv::Mat>{Person(cv::Size(7680, 4320))}; }),
               .args = Features("{in}/masks"),
               .exit_code = 0,  // a valid mask, only large: read and measured like any other
               .outputs = {"candidates.csv"}});
  c.push_back({.id = "masks_changing_size",
               .command = "features",
               .make = Masks([] { return std::vector<cv::Mat>{Person(cv::Size(320, 240)), Person(cv::Size(320, 240)), Person(cv::Size(160, 120))}; }),
               .args = Features("{in}/masks"),
               .messages = {"{in}/masks/mask_00002.png", "size 160x120 differs from the sequence's 320x240"}});
  c.push_back({.id = "masks_changing_size_label",
               .command = "label",
               .make = Masks([] { return std::vector<cv::Mat>{Person(cv::Size(320, 240)), Person(cv::Size(160, 120))}; }),
               .args = {"label", "--mode", "intra", "--masks", "{in}/masks", "--out", "{out}/track.csv"},
               .messages = {"{in}/masks/mask_00001.png", "size 160x120 differs"}});
  c.push_back({.id = "masks_not_an_image",
               .command = "features",
               .make =
                   [](const Dirs& d) {
                     cv::imwrite((d.in / "masks/mask_00000.png").string(), Person(cv::Size(320, 240)));
                     WriteBytes(d.in / "masks/mask_00001.png", "\x89PNG\r\n\x1a\n but nothing after");
                     return std::string();
                   },
               .args = Features("{in}/masks"),
               .messages = {"{in}/masks/mask_00001.png", "not a readable image"}});

  // Clips: NaN and infinite values in BVH motion ----------------------------------------------
  for (const auto& value : std::vector<std::pair<std::string, std::string>>{{"nan", "nan"}, {"inf", "inf"}, {"huge", "1e999"}}) {
    const std::string id = value.first, token = value.second;
    c.push_back({.id = "clip_" + id + "_check",
                 .command = "check",
                 .make = EditedBvh("clip.bvh", [token](std::string* t) { SetMotionValue(t, 2, 7, token); }),
                 .args = {"check", "{in}/clip.bvh"},
                 .messages = {"{in}/clip.bvh: BVH", "1 NaN/Inf values", "clip.bvh:190: frame 2: joint 'LHipJoint' Yrotation is '" + token + "'",
                              "FAILED: 1 error"}});
    c.push_back({.id = "clip_" + id + "_retarget",
                 .command = "retarget",
                 .make = EditedBvh("clip.bvh", [token](std::string* t) { SetMotionValue(t, 2, 7, token); }),
                 .args = {"retarget", "-q", "--source", "{in}/clip.bvh", "--target", "{src}/" + std::string(kCmuBvh), "--out", "{out}/on_cmu.bvh"},
                 .messages = {"{in}/clip.bvh:190", token}});
  }

  // Rigs: NaN and infinite values, cycles, duplicates, missing joints ----------------------------
  const std::string rig = "rigs/vitruvian.json";
  const std::string map = "rigs/maps/vitruvian.json";
  const auto rig_row = [&](const std::string& id, std::function<void(json*)> edit, std::vector<std::string> messages,
                           std::function<void(std::string*)> text_edit = nullptr) {
    c.push_back({.id = id,
                 .command = "capture --rig",
                 .make = EditedJson(rig, "rig.json", std::move(edit), std::move(text_edit)),
                 .args = Capture(video, {"--rig", "{in}/rig.json", "-o", "{out}/clip.bvh"}),
                 .messages = std::move(messages)});
  };
  rig_row("rig_json_nan_offset", [](json* r) { (*r)["joints"][3]["offset"][1] = 123456.5; },
          {"{in}/rig.json", "not valid JSON"}, [](std::string* t) { ReplaceFirst(t, "123456.5", "NaN"); });
  rig_row("rig_json_infinite_offset", [](json* r) { (*r)["joints"][3]["offset"][1] = 123456.5; },
          {"{in}/rig.json", "not valid JSON"}, [](std::string* t) { ReplaceFirst(t, "123456.5", "1e999"); });
  rig_row("rig_json_infinite_limit",
          [](json* r) {
            for (json& j : (*r)["joints"]) {
              if (j.contains("limits_deg") && j["limits_deg"].contains("x")) {
                j["limits_deg"]["x"][0] = 123456.5;
                break;
              }
            }
          },
          {"{in}/rig.json", "not valid JSON"}, [](std::string* t) { ReplaceFirst(t, "123456.5", "-1e999"); });
  c.push_back({.id = "rig_json_huge_offset",
               .command = "capture --rig",
               .make = EditedJson(rig, "rig.json", [](json* r) { (*r)["joints"][3]["offset"][1] = 1e308; }),
               .args = Capture(video, {"--rig", "{in}/rig.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/rig.json", "joints[3]", ".offset"}});
  rig_row("rig_json_cycle",
          [](json* r) {
            json& j = (*r)["joints"];
            j[1]["parent"] = j[2]["name"];
            j[2]["parent"] = j[1]["name"];
          },
          {"{in}/rig.json", "joints[1]", ".parent: unknown joint", "cycles cannot occur"});
  rig_row("rig_json_duplicate_joint", [](json* r) { (*r)["joints"][2]["name"] = (*r)["joints"][1]["name"]; },
          {"{in}/rig.json", "joints[2]", "duplicate joint name"});
  rig_row("rig_json_unknown_parent", [](json* r) { (*r)["joints"][3]["parent"] = "no_such_joint"; },
          {"{in}/rig.json", "joints[3]", "unknown joint 'no_such_joint'"});
  rig_row("rig_json_missing_offset", [](json* r) { (*r)["joints"][4].erase("offset"); }, {"{in}/rig.json", "joints[4]", ".offset: missing"});
  // A rig without a joint its bone map needs: the head is gone (its children too).
  rig_row("rig_json_role_joint_absent",
          [](json* r) {
            json kept = json::array();
            std::set<std::string> dropped = {"head"};
            for (const json& j : (*r)["joints"]) {
              if (j["name"] == "head" || (j["parent"].is_string() && dropped.count(j["parent"].get<std::string>()))) {
                dropped.insert(j["name"].get<std::string>());
              } else {
                kept.push_back(j);
              }
            }
            (*r)["joints"] = kept;
          },
          {"roles.head", "the skeleton has no joint 'head'"});

  // Rig files read as retargeting targets (BVH, glTF) ------------------------------------------
  c.push_back({.id = "rig_bvh_nan_offset",
               .command = "retarget --target",
               .make = EditedBvh("rig.bvh", [](std::string* t) { ReplaceFirst(t, "OFFSET 2.49329 -6.85026 0.00000", "OFFSET 2.49329 nan 0.00000"); }),
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{in}/rig.bvh", "--out", "{out}/out.bvh"},
               .messages = {"{in}/rig.bvh:16", "the OFFSET of joint 'LeftKnee' has a non-finite value 'nan'"}});
  c.push_back({.id = "rig_bvh_duplicate_joint",
               .command = "retarget --target",
               .make = EditedBvh("rig.bvh", [](std::string* t) { ReplaceFirst(t, "JOINT LeftKnee", "JOINT LeftHip"); }),
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{in}/rig.bvh", "--out", "{out}/out.bvh"},
               .messages = {"{in}/rig.bvh:14", "duplicate joint name 'LeftHip'"}});
  // Three nodes, each the child of the one before, the first the child of the last: every
  // node has one parent, so only following the children finds the loop.
  const auto gltf_cycle = [](const Dirs& d) {
    WriteBytes(d.in / "cycle.gltf", R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
 "nodes": [{"name": "Hips", "children": [1]}, {"name": "Spine", "children": [2]}, {"name": "Head", "children": [0]}],
 "skins": [{"joints": [0, 1, 2]}]})");
    return std::string();
  };
  c.push_back({.id = "rig_gltf_cycle",
               .command = "retarget --target",
               .make = gltf_cycle,
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{in}/cycle.gltf", "--out", "{out}/out.bvh"},
               .messages = {"{in}/cycle.gltf", "cycle"}});
  c.push_back({.id = "rig_gltf_cycle_check",
               .command = "check",
               .make = gltf_cycle,
               .args = {"check", "{in}/cycle.gltf"},
               .messages = {"{in}/cycle.gltf", "cycle"}});

  // Bone maps naming bones absent from the rig; a required role absent --------------------------
  c.push_back({.id = "bone_map_bone_absent",
               .command = "capture --rig-map",
               .make = EditedJson(map, "map.json", [](json* m) { (*m)["roles"]["left_knee"] = "NoSuchBone"; }),
               .args = Capture(video, {"--rig-map", "{in}/map.json", "-o", "{out}/clip.bvh"}),
               .messages = {"roles.left_knee", "the skeleton has no joint 'NoSuchBone'"}});
  c.push_back({.id = "bone_map_role_missing",
               .command = "capture --rig-map",
               .make = EditedJson(map, "map.json", [](json* m) { (*m)["roles"].erase("left_knee"); }),
               .args = Capture(video, {"--rig-map", "{in}/map.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/map.json", "roles.left_knee: missing"}});
  c.push_back({.id = "bone_map_bone_absent_retarget",
               .command = "retarget --map",
               .make = EditedJson("rigs/maps/cmu_131.json", "map.json", [](json* m) { (*m)["roles"]["head"] = "NoSuchBone"; }),
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{src}/" + std::string(kCmuBvh), "--map",
                        "{in}/map.json", "--out", "{out}/out.bvh"},
               .messages = {"roles.head", "NoSuchBone"}});

  // Tracking profiles with missing fields --------------------------------------------------------
  const std::string profile = "rigs/profiles/biped_standing.json";
  c.push_back({.id = "profile_field_missing",
               .command = "capture --profile",
               .make = EditedJson(profile, "profile.json", [](json* p) { (*p)["classes"]["left_hand"].erase("prior"); }),
               .args = Capture(video, {"--profile", "{in}/profile.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/profile.json", "classes.left_hand.prior: missing"}});
  c.push_back({.id = "profile_class_missing",
               .command = "capture --profile",
               .make = EditedJson(profile, "profile.json", [](json* p) { (*p)["classes"].erase("right_foot"); }),
               .args = Capture(video, {"--profile", "{in}/profile.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/profile.json", "classes.right_foot: missing"}});
  c.push_back({.id = "profile_version_missing",
               .command = "capture --profile",
               .make = EditedJson(profile, "profile.json", [](json* p) { p->erase("version"); }),
               .args = Capture(video, {"--profile", "{in}/profile.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/profile.json", "version"}});

  // Output folders that cannot be written ---------------------------------------------------------
  const auto blocker = [](const Dirs& d) {
    WriteBytes(d.in / "blocker", "a regular file where a folder is expected\n");
    return std::string();
  };
  c.push_back({.id = "output_parent_is_a_file",
               .command = "capture",
               .make = blocker,
               .args = Capture(video, {"-o", "{in}/blocker/clip.bvh", "--report", "{out}/report.json"}),
               .messages = {"{in}/blocker/clip.bvh", "Not a directory"},
               .check_dirs = {"{in}", "{out}"}});
  c.push_back({.id = "output_parent_is_a_file_features",
               .command = "features",
               .make = blocker,
               .args = Features("{seq}/front/masks", "{in}/blocker/candidates.csv"),
               .messages = {"{in}/blocker/candidates.csv", "Not a directory"},
               .check_dirs = {"{in}"}});
  c.push_back({.id = "output_parent_is_a_file_segment",
               .command = "segment",
               .make = blocker,
               .args = {"segment", "-q", "--input", video, "--background", "{seq}/front/background.png", "--out", "{in}/blocker/masks"},
               .messages = {"{in}/blocker/masks"},
               .check_dirs = {"{in}"}});
  c.push_back({.id = "output_folder_read_only",
               .command = "capture",
               .make =
                   [](const Dirs& d) {
                     if (IsRoot()) return std::string("running as root, where chmod does not stop writes: output_parent_is_a_file covers it");
                     fs::permissions(d.out, fs::perms::owner_read | fs::perms::owner_exec);
                     return std::string();
                   },
               .args = Capture(video),
               .messages = {"{out}/clip.bvh", "Permission denied"},
               .cleanup = [](const Dirs& d) { fs::permissions(d.out, fs::perms::owner_all); }});

  // A full disk ------------------------------------------------------------------------------
  c.push_back({.id = "disk_full_file_size_limit",
               .command = "capture",
               .args = Capture(video, {"-o", "{out}/clip.bvh", "--report", "{out}/report.json"}),
               .messages = {"{out}/clip.bvh", "disk full or file too large"},
               .file_size_limit = 4096});
  c.push_back({.id = "disk_full_file_size_limit_features",
               .command = "features",
               .args = Features("{seq}/front/masks"),
               .messages = {"{out}/candidates.csv", "disk full or file too large"},
               .file_size_limit = 512});
  c.push_back({.id = "disk_full_file_size_limit_segment",
               .command = "segment",
               .args = {"segment", "-q", "--input", video, "--background", "{seq}/front/background.png", "--out", "{out}/masks", "--report",
                        "{out}/report.csv"},
               // The first mask (about 1.2 kB) already passes the limit, and neither it nor the
               // report may stay behind.
               .messages = {"cannot write output file '{out}/masks/mask_00000.png'", "disk full or file too large"},
               .file_size_limit = 256});
  c.push_back({.id = "disk_full_file_size_limit_segment_masks",
               .command = "segment",
               .args = {"segment", "-q", "--input", video, "--background", "{seq}/front/background.png", "--out", "{out}/masks"},
               .messages = {"{out}/masks/mask_00000.png", "disk full or file too large"},
               .file_size_limit = 1});
  c.push_back({.id = "disk_full_tmpfs",
               .command = "capture",
               .make = [](const Dirs& d) { return MountSmallTmpfs(d, 16); },
               .args = Capture(video, {"-o", "{in}/small/clip.bvh", "--report", "{in}/small/report.json"}),
               .messages = {"{in}/small/", "disk full or file too large"},
               .check_dirs = {"{in}/small"},
               .cleanup = [](const Dirs& d) { ::umount((d.in / "small").c_str()); }});

  // Interruptions: Ctrl-C and SIGTERM mid-run --------------------------------------------------
  for (const auto& [name, sig] : std::vector<std::pair<std::string, int>>{{"sigint", SIGINT}, {"sigterm", SIGTERM}}) {
    c.push_back({.id = "capture_" + name,
                 .command = "capture",
                 .make = LongSequence("frames", "frame", 600),
                 .args = Capture("{in}/long", {"-o", "{out}/clip.bvh", "--glb", "{out}/clip.glb", "--report", "{out}/report.json", "--overlay",
                                               "{out}/overlay.avi"}),
                 .exit_code = 130,
                 .messages = {"geomocap capture: interrupted after", "frames; no output written"},
                 .signal = sig,
                 .signal_entries = 4,
                 .signal_delay_ms = 300});  // 600 frames: well before the end
    c.push_back({.id = "batch_capture_" + name,
                 .command = "batch capture",
                 .make = LongVideo("long.avi", 20),
                 .args = {"batch", "capture", "-q", "--folder", "{in}/takes", "--out", "{out}", "--jobs", "1", "--", "--background",
                          "{seq}/front/background.png"},
                 .exit_code = 130,
                 .messages = {"interrupted", "unfinished ones left no output"},
                 .logs = {"long.log"},  // the capture's log is kept (tests/batch), never its outputs
                 .signal = sig,
                 .signal_entries = 2});
  }
  c.push_back({.id = "features_sigterm",
               .command = "features",
               .make = LongSequence("masks", "mask", 1500),
               .args = Features("{in}/long"),
               .exit_code = 130,
               .messages = {"geomocap features: interrupted after", "frames; no output written"},
               .signal = SIGTERM,
               .signal_delay_ms = 100});
  c.push_back({.id = "segment_sigterm",
               .command = "segment",
               .make = LongSequence("frames", "frame", 600),
               .args = {"segment", "-q", "--input", "{in}/long", "--background", "{seq}/front/background.png", "--out", "{out}/masks.avi",
                        "--report", "{out}/report.csv"},
               .exit_code = 130,
               .messages = {"geomocap segment: interrupted after"},
               .signal = SIGTERM,
               .signal_entries = 2,
               .signal_delay_ms = 200});
  c.push_back({.id = "segment_sigterm_mask_folder",
               .command = "segment",
               .make = LongSequence("frames", "frame", 600),
               .args = {"segment", "-q", "--input", "{in}/long", "--background", "{seq}/front/background.png", "--out", "{out}/masks"},
               .exit_code = 130,
               .messages = {"geomocap segment: interrupted after"},
               .signal = SIGTERM,
               .signal_entries = 1,  // the mask folder; masks are written into it meanwhile
               .signal_delay_ms = 200});
  c.push_back({.id = "roundtrip_sigterm",
               .command = "roundtrip",
               .args = {"roundtrip", "--motion", "walk", "--size", "160x120", "--frames", "30", "--out", "{out}/roundtrip.md"},
               .exit_code = 130,
               .messages = {"geomocap roundtrip: interrupted; no output written"},
               .signal = SIGTERM});
  // Outputs that are not ours to replace (issue 26) ---------------------------------------------
  // A FIFO, a link to /dev/null, a device node, a folder where a file goes: refused before any
  // work, the node left as it was. (Before, the rename replaced the node with a regular file,
  // exit 0; as root, --report /dev/null replaced the machine's /dev/null.)
  c.push_back({.id = "output_is_a_fifo",
               .command = "capture",
               .make = [](const Dirs& d) { return ::mkfifo((d.in / "report.json").c_str(), 0600) == 0 ? std::string() : std::string("mkfifo failed"); },
               .args = Capture(video, {"-o", "{out}/clip.bvh", "--report", "{in}/report.json"}),
               .messages = {"cannot write output file '{in}/report.json': it is a FIFO, not a regular file (refusing to replace it)"},
               .check_dirs = {"{in}", "{out}"},
               .verify = StillA("{in}/report.json", S_IFIFO)});
  c.push_back({.id = "output_is_a_link_to_dev_null",
               .command = "capture",
               .make =
                   [](const Dirs& d) {
                     fs::create_symlink("/dev/null", d.in / "report.json");
                     return std::string();
                   },
               .args = Capture(video, {"-o", "{out}/clip.bvh", "--report", "{in}/report.json"}),
               .messages = {"'{in}/report.json': it is a character device, not a regular file"},
               .check_dirs = {"{in}", "{out}"},
               .verify = StillA("{in}/report.json", S_IFLNK)});
  c.push_back({.id = "output_is_a_device_node",
               .command = "track3d --out",
               .make =
                   [](const Dirs& d) {
                     if (!IsRoot()) return std::string("not root: making a device node needs root (output_is_a_link_to_dev_null covers it)");
                     if (::mknod((d.in / "points").c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) {
                       return std::string("mknod is not permitted here (") + std::strerror(errno) + "); output_is_a_link_to_dev_null covers it";
                     }
                     return std::string();
                   },
               .args = {"track3d", "-q", "--front", "{src}/examples/sample_masks/masks", "--out", "{in}/points"},
               .messages = {"'{in}/points': it is a character device, not a regular file"},
               .check_dirs = {"{in}"},
               .verify = StillA("{in}/points", S_IFCHR)});
  c.push_back({.id = "output_is_a_directory",
               .command = "capture",
               .make =
                   [](const Dirs& d) {
                     fs::create_directories(d.out / "report.json");
                     return std::string();
                   },
               .args = Capture(video, {"-o", "{out}/clip.bvh", "--report", "{out}/report.json"}),
               .messages = {"cannot write output file '{out}/report.json': Is a directory"},
               .verify = StillA("{out}/report.json", S_IFDIR)});

  // Outputs that are an input, or each other: refused before any work, the input intact.
  c.push_back({.id = "output_is_the_input_report",
               .command = "capture",
               .make = CopiedVideo("in.avi"),
               .args = Capture("{in}/in.avi", {"-o", "{out}/clip.bvh", "--report", "{in}/in.avi"}),
               .messages = {"--report '{in}/in.avi' is the input '{in}/in.avi' (the same file): writing it would destroy the input"},
               .check_dirs = {"{in}", "{out}"},
               .verify = VideoUntouched("in.avi")});
  c.push_back({.id = "output_is_the_input_overlay",
               .command = "capture",
               .make = CopiedVideo("in.avi"),
               .args = Capture("{in}/in.avi", {"-o", "{out}/clip.bvh", "--overlay", "{in}/in.avi"}),
               .messages = {"--overlay '{in}/in.avi' is the input"},
               .check_dirs = {"{in}", "{out}"},
               .verify = VideoUntouched("in.avi")});
  c.push_back({.id = "output_is_the_input_through_a_hard_link",
               .command = "capture",
               .make =
                   [](const Dirs& d) {
                     CopiedVideo("in.avi")(d);
                     fs::create_hard_link(d.in / "in.avi", d.out / "same.avi");
                     return std::string();
                   },
               .args = Capture("{in}/in.avi", {"-o", "{out}/clip.bvh", "--overlay", "{out}/same.avi"}),
               .messages = {"--overlay '{out}/same.avi' is the input '{in}/in.avi'"},
               .check_dirs = {"{in}", "{out}"},
               .verify = VideoUntouched("in.avi")});
  c.push_back({.id = "output_is_the_input_segment",
               .command = "segment",
               .make = CopiedVideo("in.avi"),
               .args = {"segment", "-q", "--input", "{in}/in.avi", "--background", "{seq}/front/background.png", "--out", "{in}/in.avi"},
               .messages = {"--out '{in}/in.avi' is the input '{in}/in.avi'"},
               .check_dirs = {"{in}"},
               .verify = VideoUntouched("in.avi")});
  for (const auto& [id, args] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"output_is_the_input_retarget_source", {"--source", "{in}/clip.bvh", "--target", "{src}/" + std::string(kCmuBvh), "--out", "{in}/clip.bvh"}},
           {"output_is_the_input_retarget_target", {"--source", "{src}/" + std::string(kCmuBvh), "--target", "{in}/clip.bvh", "--out", "{in}/clip.bvh"}}}) {
    std::vector<std::string> all = {"retarget", "-q", "--map", "{src}/rigs/maps/cmu_131.json", "--source-map", "{src}/rigs/maps/cmu_131.json"};
    all.insert(all.end(), args.begin(), args.end());
    c.push_back({.id = id,
                 .command = "retarget",
                 .make = EditedBvh("clip.bvh", [](std::string*) {}),
                 .args = all,
                 .messages = {"--out '{in}/clip.bvh' is the input '{in}/clip.bvh'"},
                 .check_dirs = {"{in}"},
                 .verify = [](const Dirs& d) {
                   return ReadBytes(d.in / "clip.bvh") == ReadBytes(test::SourceDir() / kCmuBvh) ? std::string() : "clip.bvh was overwritten";
                 }});
  }
  c.push_back({.id = "two_outputs_one_path",
               .command = "capture",
               .args = Capture(video, {"-o", "{out}/clip.bvh", "--report", "{out}/./clip.bvh"}),
               .messages = {"-o '{out}/clip.bvh' and --report '{out}/./clip.bvh' are the same file"}});

  // Values that become infinite when written, or that no motion holds (issue 26) ----------------
  // A BVH root 1e308 units away: finite as a double, but +-Infinity as a glTF's float (the
  // retargeted GLB held Infinity, exit 0), and flagged by check as beyond any plausible place.
  const auto far_root = EditedBvh("far.bvh", [](std::string* t) { SetMotionValue(t, 1, 0, "1e308"); });
  c.push_back({.id = "clip_huge_position_retarget_glb",
               .command = "retarget --out .glb",
               .make = [far_root](const Dirs& d) {
                 far_root(d);
                 return MakeAvatar(d, "avatar.glb");
               },
               .args = {"retarget", "-q", "--source", "{in}/far.bvh", "--source-map", "{src}/rigs/maps/cmu_131.json", "--target", "{in}/avatar.glb",
                        "--out", "{out}/out.glb"},
               .messages = {"glTF export: frame 1: joint", "is beyond what a 32-bit float holds"}});
  c.push_back({.id = "clip_huge_position_check",
               .command = "check",
               .make = far_root,
               .args = {"check", "--no-validator", "{in}/far.bvh"},
               .messages = {"frame 1: joint 'Hips' position 1e+308 units is beyond the plausible 1e6 m", "FAILED"}});
  c.push_back({.id = "clip_huge_rotation",
               .command = "retarget --source",
               .make = EditedBvh("clip.bvh", [](std::string* t) { SetMotionValue(t, 2, 7, "1e308"); }),
               .args = {"retarget", "-q", "--source", "{in}/clip.bvh", "--target", "{src}/" + std::string(kCmuBvh), "--out", "{out}/on_cmu.bvh"},
               .messages = {"{in}/clip.bvh:190", "Yrotation of joint 'LHipJoint'", "is beyond +-1e6 degrees"}});

  // Skeletons too large or too deep for any reader (issue 26): the BVH reader's 1,024 joints
  // and 256 levels hold for rig JSON, glTF and Collada/FBX too.
  c.push_back({.id = "rig_json_too_many_joints",
               .command = "capture --rig",
               .make = BigRig(1100, /*chain=*/false),
               .args = Capture(video, {"--rig", "{in}/rig.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/rig.json: 1122 joints, more than the 1024 any skeleton file may hold"}});
  c.push_back({.id = "rig_json_too_deep",
               .command = "capture --rig",
               .make = BigRig(300),
               .args = Capture(video, {"--rig", "{in}/rig.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/rig.json: joints[", "nested deeper than the 256 levels"}});
  c.push_back({.id = "rig_gltf_too_many_joints",
               .command = "retarget --target",
               .make = [](const Dirs& d) {
                 WriteBytes(d.in / "big.gltf", ManyJointsGltf(1100));
                 return std::string();
               },
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{in}/big.gltf", "--out", "{out}/out.bvh"},
               .messages = {"{in}/big.gltf: a skeleton of 1101 joints, more than the 1024"}});
  c.push_back({.id = "rig_collada_too_many_joints",
               .command = "retarget --target",
               .make = [](const Dirs& d) {
                 WriteBytes(d.in / "big.dae", ManyJointsCollada(1100, false));
                 return std::string();
               },
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{in}/big.dae", "--out", "{out}/out.bvh"},
               .messages = {"{in}/big.dae: a skeleton of", "joints, more than the 1024"}});
  c.push_back({.id = "rig_collada_too_deep",
               .command = "retarget --target",
               .make = [](const Dirs& d) {
                 WriteBytes(d.in / "deep.dae", ManyJointsCollada(300, true));
                 return std::string();
               },
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{in}/deep.dae", "--out", "{out}/out.bvh"},
               .messages = {"{in}/deep.dae: node", "is nested deeper than 256 levels"}});
  // A rig within the readers' cap but beyond what the IK poses: refused at once, naming the
  // figure (before: 222 joints took 11 s a frame, and a frame could not be interrupted).
  c.push_back({.id = "rig_json_too_large_for_ik",
               .command = "capture --rig",
               .make = BigRig(200),
               .args = Capture(video, {"--rig", "{in}/rig.json", "-o", "{out}/clip.bvh"}),
               .messages = {"222 joints, more than the 128 the IK poses"}});
  // The largest rig the IK poses: its frames are long with the Ceres points fit (`--fit
  // points`; the image fit, the default, poses this rig in about a millisecond a frame and ends
  // before the signal), and Ctrl-C stops them inside the frame (the solver's iteration callback)
  // within one iteration, leaving nothing: asserted within 3 s, which a loaded or sanitized build
  // keeps; 0.2-0.6 s measured in Release. (Before, signals were read between frames only: SIGINT
  // took 11 s, SIGTERM was ignored for 98 s.)
  for (const auto& [name, sig] : std::vector<std::pair<std::string, int>>{{"sigint", SIGINT}, {"sigterm", SIGTERM}}) {
    c.push_back({.id = "rig_json_large_" + name,
                 .command = "capture --rig",
                 .make = BigRig(kLargeRigExtraJoints),
                 .args = Capture(video, {"--rig", "{in}/rig.json", "--fit", "points", "-o", "{out}/clip.bvh", "--report", "{out}/report.json"}),
                 .exit_code = 130,
                 .messages = {"geomocap capture: interrupted after"},
                 .signal = sig,
                 .signal_entries = 2,
                 .signal_delay_ms = 3000,  // the IK of the first frames under way
                 .max_exit_after_signal_s = 3});  // 0.2-0.6 s measured on two loaded cores; 11 s and >98 s before
  }

  // Degenerate inputs (issue 26): each a named error instead of exit 0 and garbage -------------
  for (const int side : {8, 16}) {
    c.push_back({.id = "video_" + std::to_string(side) + "x" + std::to_string(side),
                 .command = "capture",
                 .make = [side](const Dirs& d) {
                   cv::VideoWriter w((d.in / "tiny.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(side, side));
                   if (!w.isOpened()) return std::string("OpenCV cannot write an MJPG AVI here");
                   for (int k = 0; k < 10; ++k) w.write(cv::Mat(side, side, CV_8UC3, cv::Scalar(40 * (k % 3), 90, 200)));
                   return std::string();
                 },
                 .args = Capture("{in}/tiny.avi"),
                 .messages = {"video '{in}/tiny.avi': " + std::to_string(side) + "x" + std::to_string(side) +
                              " pixels is too small to capture a person from (at least 32x32)"}});
  }
  rig_row("rig_json_zero_length_bone", [](json* r) { (*r)["joints"][3]["offset"] = {0, 0, 0}; },
          {"{in}/rig.json", "joints[3]", ".offset: a zero-length bone (the joint sits on its parent"});
  c.push_back({.id = "profile_map_sigma_tiny",
               .command = "capture --profile",
               .make = EditedJson(profile, "profile.json", [](json* p) { (*p)["classes"]["left_hand"]["map_sigma"] = {1e-300, 0.3}; }),
               .args = Capture(video, {"--profile", "{in}/profile.json", "-o", "{out}/clip.bvh"}),
               .messages = {"{in}/profile.json: classes.left_hand.map_sigma: expected two positive numbers in [0.001, 10]"}});
  c.push_back({.id = "bone_map_one_bone_two_limbs",
               .command = "capture --rig-map",
               .make = EditedJson(map, "map.json", [](json* m) { (*m)["roles"]["right_knee"] = (*m)["roles"]["left_knee"]; }),
               .args = Capture(video, {"--rig-map", "{in}/map.json", "-o", "{out}/clip.bvh"}),
               .messages = {"roles.left_knee and roles.right_knee are one joint", "a joint cannot stand for two limbs"}});
  c.push_back({.id = "glb_header_version_1",
               .command = "retarget --target",
               .make = [](const Dirs& d) {
                 if (std::string skip = MakeAvatar(d, "avatar.glb"); !skip.empty()) return skip;
                 std::string bytes = ReadBytes(d.in / "avatar.glb");
                 bytes[4] = 1;  // the header's version: 1 (glTF 1.0's binary extension), not 2
                 WriteBytes(d.in / "avatar.glb", bytes);
                 return std::string();
               },
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--source-map", "{src}/rigs/maps/cmu_131.json", "--target",
                        "{in}/avatar.glb", "--out", "{out}/out.glb"},
               .messages = {"{in}/avatar.glb: GLB version 1 (only glTF 2.0 is read)"}});
  c.push_back({.id = "gltf_buffer_view_out_of_range",
               .command = "retarget --target",
               .make = [](const Dirs& d) {
                 if (std::string skip = MakeAvatar(d, "avatar.gltf"); !skip.empty()) return skip;
                 json doc = ReadJson(d.in / "avatar.gltf");
                 doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 16}, {"byteLength", 1 << 30}});  // no accessor reads it
                 WriteBytes(d.in / "avatar.gltf", doc.dump());
                 return std::string();
               },
               .args = {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--source-map", "{src}/rigs/maps/cmu_131.json", "--target",
                        "{in}/avatar.gltf", "--out", "{out}/out.glb"},
               .messages = {"{in}/avatar.gltf: bufferView", "lie beyond buffer 0's"}});
  // Messages cut to a sane length: a joint name of 8 MB (one line) named in the error.
  c.push_back({.id = "message_cut",
               .command = "retarget --source",
               .make = EditedBvh("long.bvh", [](std::string* t) {
                 const std::string name(8 << 20, 'x');
                 ReplaceFirst(t, "JOINT LeftHip", "JOINT " + name);
                 ReplaceFirst(t, "JOINT RightHip", "JOINT " + name);
               }),
               .args = {"retarget", "-q", "--source", "{in}/long.bvh", "--target", "{src}/" + std::string(kCmuBvh), "--out", "{out}/on_cmu.bvh"},
               .messages = {"{in}/long.bvh:", "duplicate joint name", "more bytes)"},
               .max_output_bytes = 4096});
  // batch capture sweeps what a killed run (SIGKILL: no handler runs) left in its folder.
  c.push_back({.id = "batch_stale_temporaries_swept",
               .command = "batch capture",
               .make = [](const Dirs& d) {
                 fs::create_directories(d.in / "takes");
                 fs::copy_file(d.seq / "front/video.avi", d.in / "takes/walk.avi");
                 const pid_t child = ::fork();
                 if (child == 0) ::_exit(0);
                 ::waitpid(child, nullptr, 0);  // a process that no longer runs
                 WriteBytes(d.out / (".walk.tmp-" + std::to_string(child) + "-0.bvh"), "half a clip");
                 return std::string();
               },
               .args = {"batch", "capture", "-q", "--folder", "{in}/takes", "--out", "{out}", "--jobs", "1", "--", "--background",
                        "{seq}/front/background.png"},
               .exit_code = 0,
               .check_dirs = {"{out}"},
               .logs = {"walk.log", "walk.done"},
               .outputs = {"walk.bvh", "walk.glb", "walk.report.json"},
               .verify = [](const Dirs& d) {
                 for (const auto& e : fs::directory_iterator(d.out)) {
                   if (e.path().filename().string().find(".tmp-") != std::string::npos) return "left: " + e.path().filename().string();
                 }
                 return std::string();
               }});
  return c;
}

class Catalogue : public testing::TestWithParam<Case> {};

TEST_P(Catalogue, FailsClearlyAndLeavesNothing) {
  const Case& c = GetParam();
  if (!c.pending.empty()) GTEST_SKIP() << c.id << ": pending fix: " << c.pending;
  const fs::path root = test::MakeTempDir("bad_" + c.id);
  Dirs d{root / "in", root / "out", Sequence()};
  ASSERT_FALSE(d.seq.empty()) << "the walk could not be rendered";
  fs::create_directories(d.in);
  fs::create_directories(d.out);
  if (c.make) {
    const std::string skip = c.make(d);
    if (!skip.empty()) {
      fs::remove_all(root);
      GTEST_SKIP() << c.id << ": " << skip;
    }
  }
  std::vector<std::string> args;
  for (const std::string& a : c.args) args.push_back(Expand(a, d));
  std::vector<std::pair<fs::path, std::set<std::string>>> before;
  for (const std::string& dir : c.check_dirs) before.emplace_back(Expand(dir, d), Entries(Expand(dir, d)));

  RunOptions o;
  o.file_size_limit = c.file_size_limit;
  o.signal = c.signal;
  o.signal_dir = d.out;
  o.signal_entries = c.signal_entries;
  o.signal_delay_ms = c.signal_delay_ms;
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = RunGeomocap(args, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string line = "geomocap";
  for (const std::string& a : args) line += " " + a;
  SCOPED_TRACE(line);
  EXPECT_FALSE(r.timed_out) << "no answer within " << o.timeout_s << " s:\n" << r.output;
  EXPECT_EQ(r.term_signal, 0) << "killed by signal " << r.term_signal << " (" << strsignal(r.term_signal) << "):\n" << r.output;
  if (c.signal != 0) {
    EXPECT_TRUE(r.signal_sent) << "the run ended before its temporary outputs appeared:\n" << r.output;
  }
  EXPECT_EQ(r.exit_code, c.exit_code) << r.output;
  for (const std::string& m : c.messages) {
    const std::string want = Expand(m, d);
    EXPECT_NE(r.output.find(want), std::string::npos) << "the message does not say '" << want << "':\n" << r.output;
  }
  for (const char* report : {"runtime error:", "Sanitizer", "terminate called", "Assertion"}) {
    EXPECT_EQ(r.output.find(report), std::string::npos) << r.output;
  }
  for (const auto& [dir, names] : before) {
    const std::set<std::string> after = Entries(dir);
    std::string added;
    for (const std::string& n : after) {
      const bool expected = std::count(c.logs.begin(), c.logs.end(), n) + std::count(c.outputs.begin(), c.outputs.end(), n) > 0;
      if (!names.count(n) && !expected) added += " " + n;
    }
    EXPECT_TRUE(added.empty()) << "left in " << dir << ":" << added;
  }
  for (const std::string& name : c.outputs) EXPECT_TRUE(fs::is_regular_file(d.out / name)) << name << " was not written";
  if (c.max_exit_after_signal_s > 0) {
    EXPECT_LE(r.exit_after_signal_s, c.max_exit_after_signal_s) << "ended " << r.exit_after_signal_s << " s after its signal";
  }
  if (c.max_output_bytes > 0) {
    EXPECT_LE(r.output.size(), c.max_output_bytes) << "printed " << r.output.size() << " bytes";
  }
  if (c.verify) {
    const std::string wrong = c.verify(d);
    EXPECT_TRUE(wrong.empty()) << wrong;
  }
  if (c.cleanup) c.cleanup(d);
  std::printf("[ %s ] %.2f s, exit %d: %s", c.id.c_str(), seconds, r.exit_code, r.output.substr(0, 400).c_str());
  if (r.output.empty() || r.output.back() != '\n') std::printf("\n");
  fs::remove_all(root);
}

INSTANTIATE_TEST_SUITE_P(bad_inputs, Catalogue, testing::ValuesIn(Cases()),
                         [](const testing::TestParamInfo<Case>& row) { return row.param.id; });

// The untouched inputs work: the rows fail because of what they break, not because of the
// command line they share.
TEST(bad_inputs_controls, UntouchedInputsSucceed) {
  const fs::path root = test::MakeTempDir("bad_controls");
  Dirs d{root / "in", root / "out", Sequence()};
  ASSERT_FALSE(d.seq.empty());
  fs::create_directories(d.out);
  std::vector<std::vector<std::string>> runs = {
      Capture("{seq}/front/video.avi", {"-o", "{out}/clip.bvh", "--rig", "{src}/rigs/vitruvian.json", "--rig-map", "{src}/rigs/maps/vitruvian.json",
                                        "--profile", "{src}/rigs/profiles/biped_standing.json"}),
      Features("{seq}/front/masks"),
      {"check", "{src}/" + std::string(kCmuBvh)},
      {"retarget", "-q", "--source", "{src}/" + std::string(kCmuBvh), "--target", "{src}/" + std::string(kCmuBvh), "--map",
       "{src}/rigs/maps/cmu_131.json", "--out", "{out}/on_cmu.bvh"},
  };
  for (const auto& run : runs) {
    std::vector<std::string> args;
    for (const std::string& a : run) args.push_back(Expand(a, d));
    const RunResult r = RunGeomocap(args);
    EXPECT_EQ(r.exit_code, 0) << args[0] << ": " << r.output;
  }
  EXPECT_TRUE(fs::is_regular_file(d.out / "clip.bvh"));
  EXPECT_TRUE(fs::is_regular_file(d.out / "candidates.csv"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace geomocap
