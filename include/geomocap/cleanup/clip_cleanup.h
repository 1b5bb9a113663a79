// A captured clip cleaned up as an animator expects (the capture's last stage, on the whole
// clip): smoothing on quaternions, the ground plane, and foot locking held within the joint
// limits. Plain clips in and out: no images, no video.
#pragma once

#include <string_view>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/smoothing.h"

namespace geomocap::cleanup {

enum class FootLockMode { kAuto, kAlways, kNever };
enum class Smoother { kNone, kButterworth, kOneEuro };

struct CleanupOptions {
  // Ground plane: the clip is moved up or down so that this share of its frames have their
  // lowest foot point below the ground (a low percentile of the per-frame lowest foot point,
  // not the minimum, which one bad frame would set).
  bool ground = true;
  double ground_percentile = 0.05;
  // Foot locking (retarget::LockContacts on the clip's own contacts). kAuto locks when the
  // feet slide: when the mean slide per contact exceeds auto_slide_m. Off by default, as
  // measured (docs/ACCURACY.md, roundtrip): it pins the contacts it finds, but tracked feet
  // slide outside them too, and the lock's blends add skating on jumps.
  FootLockMode foot_lock = FootLockMode::kNever;
  double auto_slide_m = 0.01;
  // Looser than retargeting's (which judges clean mocap): a planted toe of a tracked clip moves
  // 0.3-1 m/s with the tracking noise (synthetic walk, two views), a swinging one 2-5 m/s;
  // 0.5 of the height per second pinned moving feet of jumping jacks (docs/ACCURACY.md).
  retarget::FootLockOptions contacts = [] {
    retarget::FootLockOptions o;
    o.height_fraction = 0.05;
    o.speed_fraction = 0.25;
    return o;
  }();
  Smoother smoother = Smoother::kButterworth;
  rig::ButterworthOptions butterworth;
  rig::OneEuroClipOptions one_euro;
};

// The smoothing levels users pick (`--smooth`): Butterworth cut-off 10, 6, 3 Hz and One Euro
// minimum cut-off 3, 1.5, 0.7 Hz for low, medium, high; kOff: no smoothing.
enum class SmoothLevel { kOff, kLow, kMedium, kHigh };
// "off", "low", "medium", "high"; false for anything else.
bool ParseSmoothLevel(std::string_view name, SmoothLevel* level);
// Sets options->smoother (kNone for kOff) and the level's cut-offs for a clip at `fps`: each at
// most 40 % of the frame rate, which a slow video cannot hold otherwise.
void SetSmoothing(SmoothLevel level, Smoother smoother, double fps, CleanupOptions* options);

// What the clean-up did and measured, before and after.
struct CleanupReport {
  double ground_shift_m = 0;     // added to the root's height
  int contacts = 0;              // foot contacts found
  bool foot_locked = false;
  double slide_before_m = 0;     // mean horizontal slide per contact, metres
  double slide_after_m = 0;
  int lock_frames_clamped = 0;   // frames where the lock's IK went past a joint limit and was brought back
  double jitter_before_deg = 0;  // rig::RotationJitterDeg
  double jitter_after_deg = 0;
};

// Smoothing, the ground plane and foot locking on a clip of `character` (Y up, metres), in
// that order: contacts are judged on the smoothed, grounded motion (tracking jitter alone
// moves a planted toe faster than a contact allows), and the lock's own blends are smooth.
// `limits` parallel to the skeleton's joints, or empty.
Status CleanUpClip(const retarget::Character& character, const std::vector<rig::JointLimits>& limits,
                   const CleanupOptions& options, rig::Clip* clip, CleanupReport* report);

// The mean horizontal slide of the toes over each contact (metres; 0 without contacts).
double MeanContactSlide(const rig::Clip& clip, const retarget::Character& character, const std::vector<retarget::Contact>& contacts);

}  // namespace geomocap::cleanup
