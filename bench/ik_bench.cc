// Inverse kinematics per frame against forward kinematics of the same limbs, in the same run.
//   baseline_fk       TwoLinkForward of the four limbs (what drawing the fitted body costs)
//   two_link          SolveTwoLink of one limb, random reachable and unreachable targets
//   planar_body       PlanarBodyFitter::Fit: the 2D model of thesis 4.2.2, four limbs (target:
//                     under 20 microseconds per frame)
//   solver_3d         ik::Solver::Solve on the vitruvian rig (1.75 m) toward hips, head top,
//                     hand tips and toes of a smooth motion, warm-started from the previous
//                     frame (target: under 2 ms per frame)
//
//   build/bench/ik_bench [--benchmark_repetitions=N]
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_report.h"
#include "geomocap/ik/planar_body.h"
#include "geomocap/ik/solver.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::bench {
namespace {

constexpr int kFrames = 256;

struct Data {
  rig::RigDefinition rig;  // scaled to 1.75 m
  std::vector<std::vector<ik::Target>> targets_3d;  // per frame of a smooth motion
  ik::PlanarBody body;
  std::vector<ik::PlanarFrame> frames;
  std::vector<Eigen::Vector2d> targets;
};

Data MakeData() {
  Data d;
  const auto rig = rig::LoadRigJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/vitruvian.json");
  const auto map = rig::LoadBoneMapJson(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/maps/vitruvian.json");
  const auto limits = ik::LoadPlanarLimits(std::string(GEOMOCAP_SOURCE_DIR) + "/rigs/limits/planar_2d.json");
  if (!rig.ok() || !map.ok() || !limits.ok()) return d;
  auto body = ik::PlanarBodyFromRig(*rig, *map, *limits);
  if (!body.ok()) return d;
  d.body = *body;
  // 3D: the rig at 1.75 m swinging its arms and legs through a slow cycle.
  d.rig = *rig;
  for (rig::Joint& j : d.rig.skeleton.joints) j.rest_offset *= 1.75;
  const rig::Skeleton& s = d.rig.skeleton;
  const char* names[] = {"hips", "head_top", "left_hand_tip", "right_hand_tip", "left_toe", "right_toe"};
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  for (int i = 0; i < 60; ++i) {
    rig::Pose p = rig::RestPose(s);
    p.root_translation = Eigen::Vector3d(0.01 * i, 0.93, 0);
    const double a = 0.6 * std::sin(i * 0.1);
    p.local_rotations[static_cast<size_t>(s.FindJoint("left_shoulder"))] = rig::EulerToQuaternion({0, -0.5 + 0.3 * a, 0.4 * a}, rig::RotationOrder::kZYX);
    p.local_rotations[static_cast<size_t>(s.FindJoint("right_shoulder"))] = rig::EulerToQuaternion({0, 0.5 + 0.3 * a, -0.4 * a}, rig::RotationOrder::kZYX);
    p.local_rotations[static_cast<size_t>(s.FindJoint("left_elbow"))] = rig::EulerToQuaternion({0, -0.8 - 0.4 * a, 0}, rig::RotationOrder::kZYX);
    p.local_rotations[static_cast<size_t>(s.FindJoint("left_hip"))] = rig::EulerToQuaternion({-0.5 * a, 0, 0}, rig::RotationOrder::kZXY);
    p.local_rotations[static_cast<size_t>(s.FindJoint("left_knee"))] = rig::EulerToQuaternion({0.4 + 0.3 * a, 0, 0}, rig::RotationOrder::kZXY);
    if (!rig::ComputeWorldTransforms(s, p, world)) return Data{};
    std::vector<ik::Target> t;
    for (const char* n : names) {
      const int j = s.FindJoint(n);
      t.push_back({j, false, world[static_cast<size_t>(j)].translation(), 1.0});
    }
    d.targets_3d.push_back(t);
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < kFrames; ++i) {
    ik::PlanarFrame f;
    f.measures.centre_of_gravity = {static_cast<float>(320 + 20 * u(rng)), 260};
    f.measures.height = 300;
    f.measures.torso_valid = true;
    f.measures.torso_angle = static_cast<float>(1.5708 + 0.2 * u(rng));
    for (int k = 1; k < 5; ++k) f.points[static_cast<size_t>(k)] = Eigen::Vector2d(320 + 150 * u(rng), 260 + 150 * u(rng));
    d.frames.push_back(f);
    d.targets.emplace_back(1.5 * u(rng), 1.5 * u(rng));
  }
  return d;
}

void BaselineFk(benchmark::State& state, const Data* d) {
  size_t i = 0;
  Eigen::Vector2d m, t;
  for (auto _ : state) {
    const ik::PlanarFrame& f = d->frames[i++ % d->frames.size()];
    for (int k = 0; k < ik::kNumLimbs; ++k) {
      ik::TwoLinkForward(d->body.limbs[static_cast<size_t>(k)], {f.measures.centre_of_gravity.x, 0}, f.measures.torso_angle,
                         {0.3 * k, 0.2 * k}, &m, &t);
      benchmark::DoNotOptimize(t);
    }
  }
}

void TwoLink(benchmark::State& state, const Data* d) {
  ik::TwoLinkChain c;
  c.l1 = 1, c.l2 = 0.8, c.bend_min = -2.6, c.bend_max = 2.6;
  size_t i = 0;
  for (auto _ : state) {
    const ik::TwoLinkResult r = ik::SolveTwoLink(c, {0, 0}, 0, d->targets[i++ % d->targets.size()]);
    benchmark::DoNotOptimize(r.tip);
  }
}

void PlanarBody(benchmark::State& state, const Data* d) {
  ik::PlanarBodyFitter fitter(d->body, 1);
  ik::PlanarBodyPose pose;
  size_t i = 0;
  for (auto _ : state) {
    if (!fitter.Fit(d->frames[i % d->frames.size()], static_cast<int>(i), &pose).ok()) state.SkipWithError("fit failed");
    ++i;
    benchmark::DoNotOptimize(pose.limbs[0].tip);
  }
}

void Solver3d(benchmark::State& state, const Data* d) {
  ik::Solver solver(d->rig.skeleton, d->rig.limits, ik::Solver::Options{});
  rig::Pose pose = rig::RestPose(d->rig.skeleton);
  pose.root_translation = Eigen::Vector3d(0, 0.93, 0);
  ik::Solver::Summary summary;
  size_t i = 0;
  for (auto _ : state) {
    const auto& targets = d->targets_3d[i++ % d->targets_3d.size()];
    if (!solver.Solve(targets, &pose, &summary).ok()) state.SkipWithError("solve failed");
    benchmark::DoNotOptimize(pose.root_translation);
  }
  state.counters["residual_mm"] = 1000 * summary.residual;
  state.counters["iterations"] = summary.iterations;
}

}  // namespace
}  // namespace geomocap::bench

int main(int argc, char** argv) {
  using namespace geomocap::bench;
  const Data d = MakeData();
  if (d.frames.empty()) {
    std::fprintf(stderr, "ik_bench: could not load rigs/vitruvian.json, its bone map or rigs/limits/planar_2d.json\n");
    return 1;
  }
  benchmark::RegisterBenchmark("baseline_fk", BaselineFk, &d);
  benchmark::RegisterBenchmark("two_link", TwoLink, &d);
  benchmark::RegisterBenchmark("planar_body", PlanarBody, &d);
  benchmark::RegisterBenchmark("solver_3d", Solver3d, &d);
  const Medians m = RunAll(argc, argv);
  if (m.empty()) return 0;
  const auto base = m.find("baseline_fk");
  if (base == m.end()) return 0;
  std::printf("\nMedian of repetitions; ratio = stage / forward kinematics of the four limbs (same run)\n");
  std::printf("%-14s %12s %10s\n", "stage", "us/call", "ratio");
  for (const char* which : {"baseline_fk", "two_link", "planar_body", "solver_3d"}) {
    const auto it = m.find(which);
    if (it == m.end()) continue;
    std::printf("%-14s %12.3f %9.2fx\n", which, it->second / 1e3, it->second / base->second);
  }
  return 0;
}
