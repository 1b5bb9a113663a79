// How well a retargeted clip keeps the source's motion (issue "retargeting", Measure):
//
//   end effectors  head top, hand tips, toes: each frame's position from the hips in its
//                  skeleton's canonical frame (left, up, forward from the rest pose), divided by
//                  the standing height (head top above the lowest foot point at rest); the
//                  distance between source and target, % of height. From the hips: the travel
//                  scales with the legs' length by design, the pose with the whole height
//   foot skating   contacts found in the source (retarget::DetectFootContacts: a toe within
//                  4 % of the height of the ground, moving under 15 % of the height a second,
//                  4 frames or more); per contact, how far the toe slides horizontally from its
//                  first frame to its last, in cm for a 1.75 m subject whatever the files'
//                  units: the target's, and the source's own (the skating the source clip
//                  already has, for reference)
//   flips          the share of frames where any joint's world rotation turns more than 90
//                  degrees from the previous frame (a flipped bone)
//   bone directions each mapped bone's direction (shoulder to elbow, elbow to wrist, hip to
//                  knee, ... spine to chest: retarget.h's bones, where both skeletons give it a
//                  length) in its skeleton's canonical frame, the angle between source and
//                  target, degrees: a measure free of proportions, which arm spacing held in or
//                  legs splayed shows; also per bone, the worst bone's median
//   feet           in the source's foot contacts, the target's contact toe (or ankle, the lower)
//                  above the ground (the plane through the origin, along the canonical up), cm
//                  for a 1.75 m subject: feet under or over the floor
#pragma once

#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/pose.h"

namespace geomocap::pipeline {

struct RetargetEval {
  int frames = 0;
  double effector_median_pct = 0, effector_p90_pct = 0, effector_max_pct = 0;
  int contacts = 0;
  double source_slide_median_cm = 0, target_slide_median_cm = 0, target_slide_max_cm = 0;
  double flipped_frames_share = 0;
  double direction_median_deg = 0, direction_p90_deg = 0, direction_max_deg = 0;
  std::string worst_bone;              // the bone (its carrier role) with the largest median
  double worst_bone_median_deg = 0;
  double foot_height_median_cm = 0, foot_height_max_cm = 0;  // |height| in the source's contacts
};

// `retargeted` is `clip` on `target` (retarget::RetargetClip's output, or what a file read back
// gives). InvalidArgument when the clips' frame counts differ.
StatusOr<RetargetEval> EvaluateRetarget(const rig::Clip& clip, const retarget::Character& source, const rig::Clip& retargeted,
                                        const retarget::Character& target);

}  // namespace geomocap::pipeline
