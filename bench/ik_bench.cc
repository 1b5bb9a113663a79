// Inverse kinematics per frame against forward kinematics of the same limbs, in the same run.
//   baseline_fk       TwoLinkForward of the four limbs (what drawing the fitted body costs)
//   two_link          SolveTwoLink of one limb, random reachable and unreachable targets
//   planar_body       PlanarBodyFitter::Fit: the 2D model of thesis 4.2.2, four limbs (target:
//                     under 20 microseconds per frame)
//   solver_3d         ik::Solver::Solve on the vitruvian rig (1.75 m) toward hips, head top,
//                     hand tips and toes of a smooth motion, warm-started from the previous
//                     frame (target: under 2 ms per frame): the capture's fit before issue 21
//   body_fit_1view    ik::BodyFitter::Solve on the same motion seen by one camera (320 px per
//                     height): the five labels where the camera sees them, the silhouette of
//                     the posed capsule body as a signed-distance field (80 cells tall) with its
//                     ~120 samples, warm-started (target: under 0.5 ms per frame)
//   body_fit_2views   the same with a second, lateral camera
//
//   build/bench/ik_bench [--benchmark_repetitions=N]
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_report.h"
#include "geomocap/ik/body_fit.h"
#include "geomocap/ik/planar_body.h"
#include "geomocap/ik/solver.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::bench {
namespace {

constexpr int kFrames = 256;

// One frame of the image fit's input.
struct ImageFrame {
  std::array<ik::SilhouetteField, 2> fields;
  ik::FitProblem problem_1view, problem_2views;
};

// The silhouette of projected capsules as a field: the signed distance to their union, and the
// most interior cell of each 4 x 4 block inside as a sample.
ik::SilhouetteField CapsuleField(const std::vector<ik::ProjectedCapsule>& body, double height_px) {
  ik::SilhouetteField f;
  Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
  for (const ik::ProjectedCapsule& c : body) {
    const double r = std::max(c.radius_a, c.radius_b);
    lo = lo.cwiseMin(c.a.cwiseMin(c.b) - Eigen::Vector2d(r, r));
    hi = hi.cwiseMax(c.a.cwiseMax(c.b) + Eigen::Vector2d(r, r));
  }
  f.cell_px = height_px / 80;
  lo -= Eigen::Vector2d::Constant(0.3 * height_px), hi += Eigen::Vector2d::Constant(0.3 * height_px);
  f.origin = lo;
  f.cols = static_cast<int>((hi.x() - lo.x()) / f.cell_px) + 1;
  f.rows = static_cast<int>((hi.y() - lo.y()) / f.cell_px) + 1;
  f.height_px = height_px;
  f.signed_distance.resize(static_cast<size_t>(f.cols) * static_cast<size_t>(f.rows));
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const Eigen::Vector2d q = f.origin + f.cell_px * Eigen::Vector2d(c, r);
      double d = 1e30;
      for (const ik::ProjectedCapsule& k : body) {
        const Eigen::Vector2d e = k.b - k.a;
        const double t = e.squaredNorm() > 1e-12 ? std::clamp((q - k.a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
        d = std::min(d, (q - k.a - t * e).norm() - (k.radius_a + t * (k.radius_b - k.radius_a)));
      }
      f.signed_distance[static_cast<size_t>(r) * static_cast<size_t>(f.cols) + static_cast<size_t>(c)] = static_cast<float>(-d);
    }
  }
  for (int r = 0; r < f.rows; r += 4) {
    for (int c = 0; c < f.cols; c += 4) {
      float best = 0;
      Eigen::Vector2d at = Eigen::Vector2d::Zero();
      for (int y = r; y < std::min(f.rows, r + 4); ++y) {
        for (int x = c; x < std::min(f.cols, c + 4); ++x) {
          const float v = f.signed_distance[static_cast<size_t>(y) * static_cast<size_t>(f.cols) + static_cast<size_t>(x)];
          if (v > best) best = v, at = f.origin + f.cell_px * Eigen::Vector2d(x, y);
        }
      }
      if (best > 0) f.samples.push_back(at);
    }
  }
  return f;
}

struct Data {
  rig::RigDefinition rig;  // scaled to 1.75 m
  std::vector<std::vector<ik::Target>> targets_3d;  // per frame of a smooth motion
  ik::BodyModel capsules;
  std::vector<ImageFrame> images;  // per frame of the same motion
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
  auto roles = rig::ResolveBoneMap(*map, s);
  if (!roles.ok()) return d;
  auto body_model = ik::MakeBodyModel(s, *roles, 1.75);
  if (!body_model.ok()) return d;
  d.capsules = *body_model;
  // Cameras: 320 pixels per height (a 640x480 frame's person), front and lateral.
  constexpr double kPxPerM = 320 / 1.75;
  ik::AffineCamera front, side;
  front.a << kPxPerM, 0, 0, 0, -kPxPerM, 0;
  front.b = Eigen::Vector2d(320, 420);
  side.a << 0, 0, -kPxPerM, 0, -kPxPerM, 0;
  side.b = Eigen::Vector2d(320, 420);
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
    ik::JointFrames frames;
    for (const Eigen::Isometry3d& w : world) frames.position.push_back(w.translation()), frames.rotation.push_back(w.rotation());
    ImageFrame img;
    std::vector<ik::ProjectedCapsule> projected;
    for (int v = 0; v < 2; ++v) {
      ik::ProjectBody(d.capsules, frames, v == 0 ? front : side, &projected);
      img.fields[static_cast<size_t>(v)] = CapsuleField(projected, 320);
    }
    for (int v = 0; v < 2; ++v) {
      ik::ViewEvidence view;
      view.camera = v == 0 ? front : side;
      for (size_t k = 1; k < std::size(names); ++k) {
        const int j = s.FindJoint(names[k]);
        view.targets.push_back({j, false, Eigen::Vector3d::Zero(), view.camera.Project(world[static_cast<size_t>(j)].translation()), 1.0});
      }
      if (v == 0) img.problem_1view.views.push_back(view);
      img.problem_2views.views.push_back(view);
    }
    d.images.push_back(std::move(img));
  }
  // The fields' addresses are final now.
  for (ImageFrame& img : d.images) {
    img.problem_1view.views[0].silhouette = &img.fields[0];
    img.problem_2views.views[0].silhouette = &img.fields[0];
    img.problem_2views.views[1].silhouette = &img.fields[1];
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

void BodyFit(benchmark::State& state, const Data* d, bool two_views) {
  ik::BodyFitter fitter(d->rig.skeleton, d->rig.limits, d->capsules, ik::BodyFitter::Options{});
  rig::Pose pose = rig::RestPose(d->rig.skeleton);
  pose.root_translation = Eigen::Vector3d(0, 0.93, 0);
  ik::BodyFitter::Summary summary;
  // The first frame (from the rest pose) outside the timing.
  if (!fitter.Solve(two_views ? d->images[0].problem_2views : d->images[0].problem_1view, &pose, &summary).ok()) state.SkipWithError("solve failed");
  size_t i = 1;
  double label_mm = 0;
  long n = 0;
  for (auto _ : state) {
    const ImageFrame& img = d->images[i++ % d->images.size()];
    if (!fitter.Solve(two_views ? img.problem_2views : img.problem_1view, &pose, &summary).ok()) state.SkipWithError("solve failed");
    label_mm += 1000 * summary.label_rms, ++n;
    benchmark::DoNotOptimize(pose.root_translation);
  }
  state.counters["label_mm"] = n > 0 ? label_mm / static_cast<double>(n) : 0;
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
  benchmark::RegisterBenchmark("body_fit_1view", BodyFit, &d, false);
  benchmark::RegisterBenchmark("body_fit_2views", BodyFit, &d, true);
  Medians cpu;
  const Medians m = RunAll(argc, argv, &cpu);
  if (m.empty()) return 0;
  const auto base = m.find("baseline_fk");
  if (base == m.end()) return 0;
  const auto base_cpu = cpu.find("baseline_fk");
  std::printf("\nMedian of repetitions; ratio = stage / forward kinematics of the four limbs (same run), wall and CPU time\n");
  std::printf("%-16s %12s %10s %12s %10s\n", "stage", "us/call", "ratio", "CPU us/call", "CPU ratio");
  for (const char* which : {"baseline_fk", "two_link", "planar_body", "solver_3d", "body_fit_1view", "body_fit_2views"}) {
    const auto it = m.find(which);
    const auto ic = cpu.find(which);
    if (it == m.end() || ic == cpu.end() || base_cpu == cpu.end()) continue;
    std::printf("%-16s %12.3f %9.2fx %12.3f %9.2fx\n", which, it->second / 1e3, it->second / base->second, ic->second / 1e3,
                ic->second / base_cpu->second);
  }
  const auto old_fit = cpu.find("solver_3d");
  for (const char* which : {"body_fit_1view", "body_fit_2views"}) {
    const auto it = cpu.find(which);
    if (it != cpu.end() && old_fit != cpu.end()) std::printf("%s / solver_3d (CPU): %.2fx\n", which, it->second / old_fit->second);
  }
  return 0;
}
