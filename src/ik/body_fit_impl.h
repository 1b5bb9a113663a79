// BodyFitter's state and its cost (ik/body_fit.h): private to src/ik. The cost and its normal
// equations are body_fit_cost.cc; the Levenberg-Marquardt loop, the set-up and Solve are
// body_fit.cc.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "geomocap/ik/body_fit.h"

namespace geomocap::ik {

inline constexpr size_t kMaxChain = 64;  // parameters a point can depend on (root 6 + 3 per ancestor)

struct BodyFitter::Impl {
  rig::Skeleton skeleton;
  std::vector<rig::JointLimits> limits;
  BodyModel body;
  Options options;

  // Parameters: 0-2 root translation, 3-5 a rotation of the root about the world axes (an
  // increment: the root's orientation is kept as a matrix), then the free Euler axes of the
  // joints in joint order.
  int num_params = 6;
  std::vector<std::array<int, 3>> param;  // per joint, by axis: parameter index, -1 when locked
  std::vector<double> lo, hi;             // per parameter (the root's: unbounded)
  std::vector<double> rest_w;             // per parameter: rest_weight x stiffness
  std::vector<std::vector<int>> chain;    // per joint: its ancestors below the root and itself, root side first

  struct State {
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    std::vector<Eigen::Vector3d> angles;  // per joint, by axis
  };
  State x, trial, previous;
  bool started = false;

  // Forward kinematics of the state last evaluated.
  JointFrames frames;
  std::vector<std::array<Eigen::Vector3d, 3>> axes;  // per joint, by axis: world axis of that angle
  std::vector<ProjectedCapsule> projected;

  // Graduated non-convexity: the robust losses' scales times this, from a wide start down to 1
  // over the first iterations, so that far residuals of a cold start still pull.
  double loss_scale = 1;
  int rejected = 0;
  bool silhouettes = true;  // false: the silhouette terms are left out (a cold start's first stage)
  bool inside = true;       // false: the inside term is left out (its second stage)
  bool stopped = false;     // Options::cancelled said so: every Minimise returns at once
  Eigen::MatrixXd h, system;
  Eigen::VectorXd g, delta, rhs;
  std::vector<char> fixed;

  struct Stats {
    double label_sq = 0, target_sq = 0;
    long labels = 0, targets = 0;
  };

  // Forward kinematics of `s` into frames and axes.
  void Fk(const State& s);

  // The Jacobian of a point `p` rigid in joint `j`'s frame: per parameter it depends on, d p / d
  // parameter.
  struct PointJacobian {
    int n = 0;
    int index[kMaxChain];
    Eigen::Vector3d column[kMaxChain];
  };
  void Jacobian(int j, const Eigen::Vector3d& p, PointJacobian* out) const;

  // Adds rows r = G p-residual with weight w: H += w J^T J, g += w J^T r (J = G dp/dq).
  template <int M>
  void Accumulate(const PointJacobian& jac, const Eigen::Matrix<double, M, 3>& gmat, const Eigen::Matrix<double, M, 1>& r, double w) {
    double v[static_cast<size_t>(M)][kMaxChain];
    for (int c = 0; c < jac.n; ++c) {
      const Eigen::Matrix<double, M, 1> col = gmat * jac.column[static_cast<size_t>(c)];
      for (int m = 0; m < M; ++m) v[m][c] = col[m];
    }
    for (int a = 0; a < jac.n; ++a) {
      const int ia = jac.index[a];
      double ga = 0;
      for (int m = 0; m < M; ++m) ga += v[m][a] * r[m];
      g[ia] += w * ga;
      for (int b = a; b < jac.n; ++b) {
        double s = 0;
        for (int m = 0; m < M; ++m) s += v[m][a] * v[m][b];
        const int ib = jac.index[b];
        if (ia <= ib) {
          h(ia, ib) += w * s;
        } else {
          h(ib, ia) += w * s;
        }
      }
    }
  }

  Eigen::Vector3d TargetPoint(int joint, bool end_site, const Eigen::Vector3d& local) const {
    Eigen::Vector3d l = local;
    if (end_site) l += *skeleton.joints[static_cast<size_t>(joint)].end_site;
    return frames.position[static_cast<size_t>(joint)] + frames.rotation[static_cast<size_t>(joint)] * l;
  }

  // The cost at `s`; with `build`, the normal equations at `s` too. `stats`: the unweighted
  // label and target residuals. Each term adds its cost (and its rows) and returns the cost.
  double Evaluate(const FitProblem& problem, const State& s, bool build, Stats* stats);
  double LabelTerms(const ViewEvidence& view, bool build, Stats* stats);
  double InsideTerms(const ViewEvidence& view, bool build);
  double CoverTerms(const ViewEvidence& view, bool build);
  double TargetTerms(const FitProblem& problem, bool build, Stats* stats);
  double HeadingTerm(const FitProblem& problem, const State& s, bool build);
  double PriorTerms(const State& s, bool build);

  // Levenberg-Marquardt from `at` for at most `iterations` steps; the robust losses start
  // `widen` times wider (halving to 1 each iteration when `narrow`, else held). Returns the
  // iterations taken; `initial` (when given) the starting cost. Stops at once (setting
  // `stopped`) when Options::cancelled says so.
  int Minimise(const FitProblem& problem, State* at, int iterations, double widen, bool narrow, double* initial);
  void Step(const State& from, const Eigen::VectorXd& d, State* to) const;
};

}  // namespace geomocap::ik
