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
  std::chrono::steady_clock::time_point started_writing{};
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (o.signal != 0 && !r.signal_sent) {
      const auto now = std::chrono::steady_clock::now();
      if (started_writing == std::chrono::steady_clock::time_point{} && Entries(o.signal_dir).size() >= entries_before + o.signal_entries) {
        started_writing = now;
      }
      if (started_writing != std::chrono::steady_clock::time_point{} && now - started_writing >= std::chrono::milliseconds(o.signal_delay_ms)) {
        ::kill(pid, o.signal);
        r.signal_sent = true;
      }
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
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
