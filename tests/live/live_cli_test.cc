// `geomocap live` end to end on the capture sequence (tests/capture: a person walking, 320x240,
// 90 frames at 30 fps) played at its rate: one run with a WebSocket client, an OSC listener on
// --vmc and --record, whose three outputs must agree frame for frame; Ctrl-C ending a run with
// the recording committed; bad inputs failing before any work with clear errors (no camera, a
// bad video, a port in use, an unresolvable VMC host, a missing avatar; the VMC address's own
// checks are live_server_test's).
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <netinet/in.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// GCC 12 at -O2: -Wnull-dereference inside Asio once inlined here (a false positive, as in
// src/live/ws_server.cc).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <gtest/gtest.h>
#include <lo/lo.h>
#include <nlohmann/json.hpp>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"
#include "support/test_paths.h"
#include "ws_client.h"

extern char** environ;

namespace geomocap {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const fs::path kSequence = CAPTURE_SEQUENCE_DIR;
const fs::path kVideo = kSequence / "front" / "video.avi";
const fs::path kPlate = kSequence / "front" / "background.png";

// The command running, its stdout a pipe, its stderr a file.
struct Child {
  pid_t pid = -1;
  FILE* out = nullptr;
  fs::path err;

  std::string Line() {
    char buf[512];
    return std::fgets(buf, sizeof buf, out) != nullptr ? std::string(buf) : std::string();
  }
  int Wait() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (out != nullptr) std::fclose(out);
    out = nullptr;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string Stderr() const {
    std::ifstream in(err);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

Child Spawn(const std::vector<std::string>& args, const fs::path& err) {
  int pipe_fd[2];
  EXPECT_EQ(::pipe(pipe_fd), 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> all = {GEOMOCAP_CLI, "live"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  Child c;
  c.err = err;
  EXPECT_EQ(posix_spawn(&c.pid, GEOMOCAP_CLI, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fd[1]);
  c.out = ::fdopen(pipe_fd[0], "r");
  return c;
}

int PortOf(const std::string& url) {  // "http://127.0.0.1:PORT/"
  const size_t colon = url.rfind(':');
  return colon == std::string::npos ? -1 : std::atoi(url.c_str() + colon + 1);
}

// An OSC listener: every bundle's messages, by path and first (string) argument.
struct OscBundle {
  std::vector<std::string> paths;
  std::map<std::string, std::vector<float>> bones;  // /VMC/Ext/Bone/Pos name -> p, q
  float time = -1;
};
struct OscListener {
  lo_server server = nullptr;
  std::mutex mutex;
  std::vector<OscBundle> bundles;
  OscBundle current;
  std::atomic<bool> stop{false};
  std::thread thread;

  OscListener() {
    server = lo_server_new_with_proto(nullptr, LO_UDP, nullptr);
    lo_server_add_bundle_handlers(server, &OscListener::Start, &OscListener::End, this);
    lo_server_add_method(server, nullptr, nullptr, &OscListener::Message, this);
    thread = std::thread([this] {
      while (!stop) lo_server_recv_noblock(server, 20);
    });
  }
  ~OscListener() {
    stop = true;
    thread.join();
    lo_server_free(server);
  }
  int port() { return lo_server_get_port(server); }

  static int Start(lo_timetag, void* self) {
    static_cast<OscListener*>(self)->current = OscBundle{};
    return 0;
  }
  static int End(void* self) {
    auto* l = static_cast<OscListener*>(self);
    std::lock_guard<std::mutex> lock(l->mutex);
    l->bundles.push_back(l->current);
    return 0;
  }
  // liblo's arguments point into the packet at OSC's 4-byte alignment, while lo_arg (a union
  // holding doubles) needs 8: reading a member through the pointer is undefined (UBSan says
  // so), copying the bytes is not.
  static float FloatArg(const lo_arg* a) {
    float f;
    std::memcpy(&f, static_cast<const void*>(a), sizeof f);
    return f;
  }
  static int Message(const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* self) {
    auto* l = static_cast<OscListener*>(self);
    l->current.paths.push_back(path);
    if (std::string(path) == "/VMC/Ext/Bone/Pos" && argc == 8 && std::string(types) == "sfffffff") {
      std::vector<float>& v = l->current.bones[reinterpret_cast<const char*>(argv[0])];
      for (int k = 1; k < 8; ++k) v.push_back(FloatArg(argv[k]));
    }
    if (std::string(path) == "/VMC/Ext/T" && argc == 1 && types[0] == 'f') l->current.time = FloatArg(argv[0]);
    return 0;
  }
};

TEST(LiveCli, StreamVmcAndRecordingAgreeFrameForFrame) {
  const fs::path dir = test::MakeTempDir("live_cli");
  OscListener osc;
  Child c = Spawn({kVideo.string(), "--background", kPlate.string(), "--no-browser", "--wait-client", "-q", "--vmc",
                   "127.0.0.1:" + std::to_string(osc.port()), "--record", (dir / "rec.bvh").string()},
                  dir / "stderr.txt");
  const int port = PortOf(c.Line());
  ASSERT_GT(port, 0) << c.Stderr();

  // The stream, read to its end (the command stops at the video's end and closes it).
  std::vector<nlohmann::json> poses;
  nlohmann::json skeleton;
  {
    test::WsClient client(port);
    client.Send(R"({"version":1,"type":"hello","client":"live_cli_test"})");
    try {
      for (;;) {
        nlohmann::json m = nlohmann::json::parse(client.Read());
        EXPECT_EQ(m["version"], 1);
        if (m["type"] == "skeleton") skeleton = m;
        if (m["type"] == "pose") poses.push_back(std::move(m));
      }
    } catch (const boost::system::system_error&) {
    }
  }
  ASSERT_EQ(c.Wait(), 0) << c.Stderr();
  const std::string err = c.Stderr();
  ASSERT_TRUE(skeleton.is_object()) << err;
  ASSERT_EQ(skeleton["bones"].size(), 22u);
  EXPECT_EQ(skeleton["fps"], 30.0);
  // Every frame streamed or skipped as stale (none here on an idle machine; a loaded one, or a
  // sanitizer build, falls behind the video's 30 fps and skips some); the client keeps up.
  const size_t said = err.find(" frames streamed (");
  ASSERT_NE(said, std::string::npos) << err;
  const long streamed = std::atol(err.c_str() + err.rfind(' ', said - 1) + 1);
  const long skipped = std::atol(err.c_str() + said + 18);
  EXPECT_EQ(streamed + skipped, 90) << err;
  ASSERT_GE(streamed, 20) << err;
  ASSERT_GE(static_cast<long>(poses.size()), streamed / 2) << err;
  for (size_t k = 1; k < poses.size(); ++k) EXPECT_GT(poses[k]["seq"].get<long>(), poses[k - 1]["seq"].get<long>());

  // VMC: one bundle per frame, the Unity humanoid bones by name, the hips where the stream has
  // them (X mirrored into Unity's left-handed axes).
  const std::set<std::string> unity = {"Hips", "Spine", "Chest", "Neck", "Head", "LeftUpperArm", "LeftLowerArm", "LeftHand",
                                       "RightUpperArm", "RightLowerArm", "RightHand", "LeftUpperLeg", "LeftLowerLeg", "LeftFoot",
                                       "LeftToes", "RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToes"};
  std::this_thread::sleep_for(100ms);
  {
    std::lock_guard<std::mutex> lock(osc.mutex);
    EXPECT_EQ(static_cast<long>(osc.bundles.size()), streamed);
    EXPECT_NE(err.find(std::to_string(streamed) + " VMC bundles"), std::string::npos) << err;
    std::map<int, const OscBundle*> by_frame;
    for (const OscBundle& b : osc.bundles) {
      std::set<std::string> names;
      for (const auto& [name, v] : b.bones) names.insert(name);
      EXPECT_EQ(names, unity);
      EXPECT_EQ(b.paths.front(), "/VMC/Ext/Root/Pos");
      EXPECT_EQ(b.paths.back(), "/VMC/Ext/T");
      by_frame[static_cast<int>(std::lround(b.time * 30))] = &b;
    }
    for (const nlohmann::json& m : poses) {
      const auto it = by_frame.find(m["frame"].get<int>());
      ASSERT_NE(it, by_frame.end()) << "frame " << m["frame"];
      const std::vector<float>& hips = it->second->bones.at("Hips");
      EXPECT_NEAR(hips[0], -m["root"][0].get<double>(), 1e-5);
      EXPECT_NEAR(hips[1], m["root"][1].get<double>(), 1e-5);
      EXPECT_NEAR(hips[2], m["root"][2].get<double>(), 1e-5);
    }
  }

  // The recording: passes check, and its every joint is where the stream put it.
  const std::string check = std::string(GEOMOCAP_CLI) + " check " + (dir / "rec.bvh").string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(check.c_str()), 0);
  auto bvh = rig::ReadBvh(dir / "rec.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  const rig::Clip& clip = bvh->clip;
  EXPECT_NEAR(clip.frame_time_s, 1.0 / 30, 1e-6);
  const size_t at = err.find("recorded frames ");
  ASSERT_NE(at, std::string::npos) << err;
  const int first = std::atoi(err.c_str() + at + 16);
  std::vector<Eigen::Isometry3d> world(clip.skeleton.joints.size());
  double worst = 0;
  int compared = 0;
  for (const nlohmann::json& m : poses) {
    const int k = m["frame"].get<int>() - first;
    if (k < 0 || k >= clip.num_frames() || !m.contains("positions")) continue;
    ASSERT_TRUE(rig::ComputeWorldTransforms(clip.skeleton, clip.poses[static_cast<size_t>(k)], world));
    for (size_t b = 0; b < skeleton["bones"].size(); ++b) {
      const int j = clip.skeleton.FindJoint(skeleton["bones"][b]["name"].get<std::string>());
      ASSERT_GE(j, 0) << skeleton["bones"][b]["name"];
      const Eigen::Vector3d sent(m["positions"][b][0].get<double>(), m["positions"][b][1].get<double>(), m["positions"][b][2].get<double>());
      worst = std::max(worst, (world[static_cast<size_t>(j)].translation() - sent).norm());
    }
    ++compared;
  }
  EXPECT_GE(compared, static_cast<long>(poses.size()) - 2);  // the first frames may have no pose yet
  EXPECT_LT(worst, 1e-4) << "metres, the worst joint over " << compared << " frames";
  fs::remove_all(dir);
}

TEST(LiveCli, CtrlCEndsTheSessionWithTheRecordingCommitted) {
  const fs::path dir = test::MakeTempDir("live_cli_int");
  Child c = Spawn({kVideo.string(), "--background", kPlate.string(), "--no-browser", "-q", "--record", (dir / "rec.bvh").string()},
                  dir.parent_path() / (dir.filename().string() + "_stderr.txt"));
  ASSERT_GT(PortOf(c.Line()), 0);
  std::this_thread::sleep_for(800ms);  // some 24 of the 90 frames
  ::kill(c.pid, SIGINT);
  EXPECT_EQ(c.Wait(), 0) << c.Stderr();
  EXPECT_NE(c.Stderr().find("interrupted:"), std::string::npos) << c.Stderr();
  auto bvh = rig::ReadBvh(dir / "rec.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  EXPECT_GT(bvh->clip.num_frames(), 10);
  EXPECT_LT(bvh->clip.num_frames(), 85);
  EXPECT_EQ(test::CountFiles(dir), 1u) << "the recording alone: no temporary file left";
  const std::string check = std::string(GEOMOCAP_CLI) + " check " + (dir / "rec.bvh").string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(check.c_str()), 0);
  fs::remove(c.err);
  fs::remove_all(dir);
}

TEST(LiveCli, BadInputsFailAtOnceWithClearErrors) {
  const fs::path dir = test::MakeTempDir("live_cli_bad");
  const fs::path err = dir / "stderr.txt";
  auto run = [&](const std::vector<std::string>& args, int* code) {
    Child c = Spawn(args, err);
    *code = c.Wait();
    return c.Stderr();
  };
  int code = 0;
  std::string e = run({"9", "--no-browser"}, &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(e.find("camera 9: cannot be opened"), std::string::npos) << e;

  const fs::path bad = dir / "bad.avi";
  std::ofstream(bad) << "not a video\n";
  e = run({bad.string(), "--no-browser"}, &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(e.find(bad.string()), std::string::npos) << e;

  // A port in use.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(s, 1), 0);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  const std::string port = std::to_string(ntohs(a.sin_port));
  e = run({kVideo.string(), "--background", kPlate.string(), "--no-browser", "--port", port, "--record", (dir / "r.bvh").string()}, &code);
  ::close(s);
  EXPECT_EQ(code, 1);
  EXPECT_NE(e.find("cannot listen on 127.0.0.1:" + port), std::string::npos) << e;
  EXPECT_NE(e.find("in use"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "r.bvh"));

  e = run({kVideo.string(), "--no-browser", "--vmc", "no-such-host.invalid:39539"}, &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(e.find("cannot resolve 'no-such-host.invalid'"), std::string::npos) << e;
  e = run({kVideo.string(), "--no-browser", "--avatar", (dir / "none.glb").string()}, &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(e.find("none.glb"), std::string::npos) << e;
  EXPECT_EQ(test::CountFiles(dir), 2u);  // bad.avi and stderr.txt: nothing written
  fs::remove_all(dir);
}

}  // namespace
}  // namespace geomocap
