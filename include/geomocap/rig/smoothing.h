// Smoothing a clip's motion over time: tracked poses jitter from frame to frame by more than a
// real body moves, and an animator would rather see the jitter gone at the cost of a little
// sharpness.
//
// Rotations are filtered as unit quaternions, never per Euler channel: each joint's sequence
// is first made hemisphere-continuous (q and -q are one rotation, and a sign flip would read as
// a full turn), filtered, then renormalised. The root translation is filtered per axis. Joints'
// own translations, when a clip has them, are filtered like the root's.
//
//   Butterworth  offline: a second-order low-pass run forwards and then backwards (zero lag,
//                fourth-order roll-off), the ends padded by point reflection so that the clip
//                does not bend toward zero at its first and last frames; the usual filter of
//                biomechanics for marker data (cut-off about 6 Hz for gait)
//   One Euro     live: causal, one frame at a time (Casiez et al. 2012): an exponential
//                smoother whose cut-off rises with speed, so still poses lose their jitter and
//                fast moves keep up; rotations step by slerp toward each new frame
#pragma once

#include <string>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"

namespace geomocap::rig {

struct ButterworthOptions {
  double cutoff_hz = 6.0;  // -3 dB of each pass (about -6 dB for the pair); must be below half the frame rate
};

struct OneEuroClipOptions {
  double min_cutoff_hz = 1.5;  // cut-off at rest: lower = smoother and laggier
  double beta = 0.3;           // cut-off gain per unit of speed (rad/s for rotations, m/s for the root)
  double d_cutoff_hz = 1.0;    // smoothing of the speed estimate itself
};

// In place. InvalidArgument for a cut-off not in (0, half the frame rate) or a clip that does
// not validate. Clips of fewer than 3 frames are left as they are.
Status SmoothClipButterworth(const ButterworthOptions& options, Clip* clip);
Status SmoothClipOneEuro(const OneEuroClipOptions& options, Clip* clip);

// Frame-to-frame jitter: the mean over joints and inner frames of the angle (degrees) between
// each rotation and the midpoint of its neighbours' (the second difference of the motion), so
// that smooth motion of any speed scores near 0.
double RotationJitterDeg(const Clip& clip);

}  // namespace geomocap::rig
