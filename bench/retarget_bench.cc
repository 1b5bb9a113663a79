// Retargeting speed: a 10,000-frame clip onto another skeleton, against forward kinematics of
// the source clip in the same run (what any retargeter must at least do once a frame).
//
//   baseline_fk        rig::ComputeWorldTransforms over the 10,000 source frames
//   retarget           retarget::RetargetClip: the vitruvian rig's motion onto an A-pose rig
//                      of other proportions (target: under 1 s)
//   retarget_footlock  the same plus retarget::DetectFootContacts and LockContacts on a clip whose
//                      feet stay planted throughout: the IK on every frame (target: under 3 s)
//
//   build/bench/retarget_bench [--benchmark_repetitions=N]
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "bench_report.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::bench {
namespace {

constexpr int kFrames = 10000;

struct Data {
  rig::Clip clip, planted;
  retarget::Character source, target;
};

bool MakeData(Data* d) {
  auto rig = rig::LoadRigJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/vitruvian.json");
  auto map = rig::LoadBoneMapJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/maps/vitruvian.json");
  if (!rig.ok() || !map.ok()) return false;
  rig::Skeleton s = rig->skeleton;
  for (rig::Joint& j : s.joints) j.rest_offset *= 1.75;
  d->clip.skeleton = d->planted.skeleton = s;
  for (int f = 0; f < kFrames; ++f) {
    rig::Pose pose = rig::RestPose(s);
    pose.root_translation = Eigen::Vector3d(0.2 * std::sin(0.01 * f), 0.93, 0.01 * f);
    rig::Pose still = rig::RestPose(s);
    still.root_translation = Eigen::Vector3d(0, 0.93 + 0.01 * std::sin(0.05 * f), 0);  // bobbing, feet on the floor
    for (size_t j = 0; j < pose.local_rotations.size(); ++j) {
      Eigen::Vector3d e;
      for (int k = 0; k < 3; ++k) {
        const double lo = rig->limits[j].min_deg[k], hi = rig->limits[j].max_deg[k];
        e[k] = ((lo + hi) / 2 + 0.4 * (hi - lo) * std::sin(0.05 * f + static_cast<double>(j) + k)) * std::numbers::pi / 180;
      }
      pose.local_rotations[j] = rig::EulerToQuaternion(e, s.joints[j].rotation_order);
    }
    d->clip.poses.push_back(pose);
    d->planted.poses.push_back(still);
  }
  auto source = retarget::MakeCharacter(s, {}, *map);
  if (!source.ok()) return false;
  d->source = *source;
  // The target: longer legs, shorter arms, an A-pose by rest rotations.
  rig::Skeleton t = s;
  rig::Pose a_rest = rig::RestPose(t);
  const int ls = source->roles[static_cast<size_t>(rig::BoneRole::kLeftShoulder)].joint;
  const int rs = source->roles[static_cast<size_t>(rig::BoneRole::kRightShoulder)].joint;
  a_rest.local_rotations[static_cast<size_t>(ls)] = Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ());
  a_rest.local_rotations[static_cast<size_t>(rs)] = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  for (rig::Joint& j : t.joints) j.rest_offset *= 1.1;
  auto target = retarget::MakeCharacter(t, a_rest, *map);
  if (!target.ok()) return false;
  d->target = *target;
  return true;
}

void BaselineFk(benchmark::State& state, const Data* d) {
  std::vector<Eigen::Isometry3d> world(d->clip.skeleton.joints.size());
  for (auto _ : state) {
    for (const rig::Pose& p : d->clip.poses) rig::ComputeWorldTransforms(d->clip.skeleton, p, world);
    benchmark::DoNotOptimize(world.data());
  }
}

void Retarget(benchmark::State& state, const Data* d) {
  for (auto _ : state) {
    auto out = retarget::RetargetClip(d->clip, d->source, d->target);
    if (!out.ok()) {
      state.SkipWithError("retarget failed");
      break;
    }
    benchmark::DoNotOptimize(out->poses.data());
  }
}

void RetargetFootLock(benchmark::State& state, const Data* d) {
  size_t contacts = 0;
  for (auto _ : state) {
    auto out = retarget::RetargetClip(d->planted, d->source, d->target);
    if (!out.ok()) {
      state.SkipWithError("retarget failed");
      break;
    }
    const auto c = retarget::DetectFootContacts(d->planted, d->source);
    retarget::LockContacts(c, d->target, {}, &*out);
    contacts = c.size();
    benchmark::DoNotOptimize(out->poses.data());
  }
  state.counters["contacts"] = static_cast<double>(contacts);
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  Data d;
  if (!MakeData(&d)) {
    std::fprintf(stderr, "retarget_bench: could not load rigs/vitruvian.json or its bone map\n");
    return 1;
  }
  benchmark::RegisterBenchmark("baseline_fk", BaselineFk, &d)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("retarget", Retarget, &d)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("retarget_footlock", RetargetFootLock, &d)->Unit(benchmark::kMillisecond);
  const Medians m = RunAll(argc, argv);
  if (m.empty()) return 0;
  const auto base = m.find("baseline_fk");
  if (base == m.end()) return 0;
  std::printf("\nMedian of repetitions, %d frames; ratio = stage / forward kinematics of the source clip (same run)\n", kFrames);
  std::printf("%-18s %12s %10s\n", "stage", "ms/clip", "ratio");
  for (const char* which : {"baseline_fk", "retarget", "retarget_footlock"}) {
    const auto it = m.find(which);
    if (it == m.end()) continue;
    std::printf("%-18s %12.1f %9.2fx\n", which, it->second / 1e6, it->second / base->second);
  }
  return 0;
}
