#include "geomocap/rig/smoothing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace geomocap::rig {
namespace {

// Second-order Butterworth low-pass by the bilinear transform (prewarped), direct form I.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

Biquad ButterworthLowPass(double cutoff_hz, double rate_hz) {
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
  Biquad f;
  f.b0 = k * k * norm;
  f.b1 = 2 * f.b0;
  f.b2 = f.b0;
  f.a1 = 2 * (k * k - 1) * norm;
  f.a2 = (1 - std::numbers::sqrt2 * k + k * k) * norm;
  return f;
}

// One pass over `x` in place, its state starting at rest on x[0] (unit DC gain), so that a
// constant signal passes unchanged from the first sample.
void FilterPass(const Biquad& f, std::vector<double>* x) {
  if (x->empty()) return;
  double x1 = (*x)[0], x2 = x1, y1 = x1, y2 = x1;
  for (double& v : *x) {
    const double y = f.b0 * v + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
    x2 = x1;
    x1 = v;
    y2 = y1;
    y1 = y;
    v = y;
  }
}

// Zero-lag filtering of `signal` (in place): padded at both ends by point reflection about
// the end values (so a ramp continues as a ramp), forward, backward, unpadded. `work` is reused.
void FiltFilt(const Biquad& f, int pad, std::vector<double>* signal, std::vector<double>* work) {
  const int n = static_cast<int>(signal->size());
  pad = std::min(pad, n - 1);
  std::vector<double>& w = *work;
  w.resize(static_cast<size_t>(n + 2 * pad));
  const std::vector<double>& s = *signal;
  for (int i = 0; i < pad; ++i) w[static_cast<size_t>(i)] = 2 * s[0] - s[static_cast<size_t>(pad - i)];
  for (int i = 0; i < n; ++i) w[static_cast<size_t>(pad + i)] = s[static_cast<size_t>(i)];
  for (int i = 0; i < pad; ++i) w[static_cast<size_t>(pad + n + i)] = 2 * s[static_cast<size_t>(n - 1)] - s[static_cast<size_t>(n - 2 - i)];
  FilterPass(f, work);
  std::reverse(w.begin(), w.end());
  FilterPass(f, work);
  std::reverse(w.begin(), w.end());
  for (int i = 0; i < n; ++i) (*signal)[static_cast<size_t>(i)] = w[static_cast<size_t>(pad + i)];
}

// Each joint's rotations made continuous in sign along the clip.
void AlignHemispheres(Clip* clip) {
  const size_t joints = clip->skeleton.joints.size();
  for (size_t f = 1; f < clip->poses.size(); ++f) {
    for (size_t j = 0; j < joints; ++j) {
      const Eigen::Quaterniond& prev = clip->poses[f - 1].local_rotations[j];
      Eigen::Quaterniond& q = clip->poses[f].local_rotations[j];
      if (prev.dot(q) < 0) q.coeffs() = -q.coeffs();
    }
  }
}

Status CheckCutoff(double cutoff_hz, const Clip& clip, const char* what) {
  const double nyquist = 0.5 * clip.frame_rate_hz();
  if (!(cutoff_hz > 0) || !(cutoff_hz < nyquist)) {
    return InvalidArgumentError(std::string(what) + ": the cut-off must be above 0 and below half the frame rate (" +
                                std::to_string(nyquist) + " Hz), not " + std::to_string(cutoff_hz));
  }
  return Status::Ok();
}

double Alpha(double cutoff_hz, double dt) {
  const double tau = 1.0 / (2 * std::numbers::pi * cutoff_hz);
  return 1.0 / (1.0 + tau / dt);
}

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2 * std::acos(std::min(1.0, std::abs(a.dot(b))));
}

}  // namespace

Status SmoothClipButterworth(const ButterworthOptions& options, Clip* clip) {
  if (Status s = clip->Validate(); !s.ok()) return s;
  if (Status s = CheckCutoff(options.cutoff_hz, *clip, "Butterworth smoothing"); !s.ok()) return s;
  const int n = clip->num_frames();
  if (n < 3) return Status::Ok();
  const Biquad f = ButterworthLowPass(options.cutoff_hz, clip->frame_rate_hz());
  // A few time constants of the filter: its start-up transient dies out inside the padding.
  const int pad = std::max(9, static_cast<int>(std::ceil(3 * clip->frame_rate_hz() / options.cutoff_hz)));
  AlignHemispheres(clip);
  std::vector<double> signal(static_cast<size_t>(n)), work;
  const size_t joints = clip->skeleton.joints.size();
  for (size_t j = 0; j < joints; ++j) {
    std::vector<Eigen::Vector4d> filtered(static_cast<size_t>(n));
    for (int c = 0; c < 4; ++c) {
      for (int k = 0; k < n; ++k) signal[static_cast<size_t>(k)] = clip->poses[static_cast<size_t>(k)].local_rotations[j].coeffs()[c];
      FiltFilt(f, pad, &signal, &work);
      for (int k = 0; k < n; ++k) filtered[static_cast<size_t>(k)][c] = signal[static_cast<size_t>(k)];
    }
    for (int k = 0; k < n; ++k) {
      Eigen::Quaterniond& q = clip->poses[static_cast<size_t>(k)].local_rotations[j];
      q.coeffs() = filtered[static_cast<size_t>(k)].normalized();
    }
  }
  const bool per_joint = !clip->poses[0].local_translations.empty();
  for (size_t j = 0; j < (per_joint ? joints : 1); ++j) {
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < n; ++k) {
        const Pose& p = clip->poses[static_cast<size_t>(k)];
        signal[static_cast<size_t>(k)] = j == 0 ? p.root_translation[c] : p.local_translations[j][c];
      }
      FiltFilt(f, pad, &signal, &work);
      for (int k = 0; k < n; ++k) {
        Pose& p = clip->poses[static_cast<size_t>(k)];
        (j == 0 ? p.root_translation[c] : p.local_translations[j][c]) = signal[static_cast<size_t>(k)];
        if (j == 0 && per_joint) p.local_translations[0][c] = signal[static_cast<size_t>(k)];
      }
    }
  }
  return Status::Ok();
}

// GCC 12 warns of a null dereference in Eigen's assignment inlined at `tstate[0] = ...` below: a
// false positive (the vector has one entry at least, the root's), silenced here only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
Status SmoothClipOneEuro(const OneEuroClipOptions& options, Clip* clip) {
  if (Status s = clip->Validate(); !s.ok()) return s;
  if (Status s = CheckCutoff(options.min_cutoff_hz, *clip, "One Euro smoothing (min cut-off)"); !s.ok()) return s;
  if (Status s = CheckCutoff(options.d_cutoff_hz, *clip, "One Euro smoothing (speed cut-off)"); !s.ok()) return s;
  if (!(options.beta >= 0) || !std::isfinite(options.beta)) return InvalidArgumentError("One Euro smoothing: beta must be 0 or more");
  const int n = clip->num_frames();
  if (n < 3) return Status::Ok();
  const double dt = clip->frame_time_s;
  const double alpha_d = Alpha(options.d_cutoff_hz, dt);
  const size_t joints = clip->skeleton.joints.size();
  std::vector<double> speed(joints, 0.0);
  std::vector<Eigen::Quaterniond> state = clip->poses[0].local_rotations;
  const bool per_joint = !clip->poses[0].local_translations.empty();
  std::vector<Eigen::Vector3d> tstate(per_joint ? joints : 1), tspeed(per_joint ? joints : 1, Eigen::Vector3d::Zero());
  tstate[0] = clip->poses[0].root_translation;
  for (size_t j = 1; j < tstate.size(); ++j) tstate[j] = clip->poses[0].local_translations[j];
  for (int k = 1; k < n; ++k) {
    Pose& p = clip->poses[static_cast<size_t>(k)];
    for (size_t j = 0; j < joints; ++j) {
      const Eigen::Quaterniond raw = p.local_rotations[j];
      speed[j] += alpha_d * (AngleBetween(state[j], raw) / dt - speed[j]);
      const double alpha = Alpha(options.min_cutoff_hz + options.beta * speed[j], dt);
      state[j] = state[j].slerp(alpha, raw).normalized();
      p.local_rotations[j] = state[j];
    }
    for (size_t j = 0; j < tstate.size(); ++j) {
      const Eigen::Vector3d raw = j == 0 ? p.root_translation : p.local_translations[j];
      tspeed[j] += alpha_d * ((raw - tstate[j]) / dt - tspeed[j]);
      const double alpha = Alpha(options.min_cutoff_hz + options.beta * tspeed[j].norm(), dt);
      tstate[j] += alpha * (raw - tstate[j]);
      (j == 0 ? p.root_translation : p.local_translations[j]) = tstate[j];
      if (j == 0 && per_joint) p.local_translations[0] = tstate[0];
    }
  }
  return Status::Ok();
}
#pragma GCC diagnostic pop

double RotationJitterDeg(const Clip& clip) {
  const size_t joints = clip.skeleton.joints.size();
  double sum = 0;
  long count = 0;
  for (size_t f = 1; f + 1 < clip.poses.size(); ++f) {
    for (size_t j = 0; j < joints; ++j) {
      const Eigen::Quaterniond& a = clip.poses[f - 1].local_rotations[j];
      Eigen::Quaterniond b = clip.poses[f + 1].local_rotations[j];
      if (a.dot(b) < 0) b.coeffs() = -b.coeffs();
      const Eigen::Quaterniond mid = a.slerp(0.5, b);
      sum += AngleBetween(mid, clip.poses[f].local_rotations[j]);
      ++count;
    }
  }
  return count == 0 ? 0.0 : sum / static_cast<double>(count) * 180.0 / std::numbers::pi;
}

}  // namespace geomocap::rig
