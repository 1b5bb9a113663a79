// Retargeting (issue "retargeting"): a clip on one skeleton played by another, keeping the
// motion's look: each mapped bone turns in the world as the source's does from its rest pose,
// whatever the two rest poses are (T-pose, A-pose) and whatever the bones' own axes.
//
// For a mapped bone with source joint s and target joint t, per frame f:
//
//   D(f)   = Rs(f) Rs(rest)^-1                 the source bone's world turn since its rest pose
//   A      = the shortest rotation taking the target bone's rest direction to the source's
//            (both in the canonical frame below), fixed for the clip: it absorbs A-pose vs
//            T-pose and different limb angles
//   Rt(f)  = D(f) A Rt(rest)                   (D and A moved into the target's world axes)
//
// so the target bone points where the source bone points and twists as it twists. Bone
// directions run from a role to the next (shoulder -> elbow -> wrist -> hand tip, hip -> knee
// -> ankle -> toe, spine -> chest -> neck -> head -> head top); the hips turn whole. Target
// joints with no role take, where the source has a joint of the same name, its local turn
// from its rest (so a clip retargeted onto its own skeleton comes back exactly, fingers and
// clavicles included); trunk joints between two mapped ones (a longer spine than the
// source's) share the turn between theirs by their place along the chain; the others keep
// their rest rotation relative to their parent.
//
// The canonical frame of each skeleton comes from its rest pose's geometry, not from file
// conventions: up from the hips to the head, left from the right hip and shoulder to the left
// ones, snapped to the file's axes when it is near them. Root motion: the hips' position, about the origin, scaled by the ratio of the hip
// heights above the feet at rest (the legs' lengths): files stand their subject on the plane
// through the origin (a BVH's rest pose need not stand on it: CMU's root OFFSET is 0), so
// the ground stays the ground.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::retarget {

// A bone outside the mapped chains that rides on one of them: an IK target the avatar's own
// solver would move (RobotExpressive's Foot.L/R, the boots' bone, hangs from the root, not from
// the shin). Retargeting carries it rigidly with `follows` as at rest.
struct Follower {
  int joint = -1;
  int follows = -1;
};

// A skeleton as retargeting sees it: its joints, its rest (bind) pose, its roles.
struct Character {
  rig::Skeleton skeleton;
  // The rest pose's local rotations (identity for a BVH; a glTF avatar's bind pose may have
  // any), its root at its rest position.
  rig::Pose rest;
  rig::ResolvedBoneMap roles{};
  std::vector<Follower> followers;  // in skeleton order; see AttachIkFeet
};

// A Character from a skeleton, its rest pose (empty local_rotations: identity) and a bone map
// that resolves on it. Errors name the role and the joints the map looked for.
StatusOr<Character> MakeCharacter(const rig::Skeleton& skeleton, const rig::Pose& rest, const rig::BoneMap& map);

struct RetargetOptions {
  bool scale_root_motion = true;  // false: the hips travel as far as the source's, unscaled
  bool same_name_joints = true;   // unmapped target joints follow the source joint of their name
  // The feet on the ground: the whole clip is moved along the target's up so that, in the
  // source's foot contacts (DetectFootContacts), the target's lowest foot point (toe or ankle)
  // is as high above the ground as the source's, scaled (the median over those frames; over
  // every frame for a clip without contacts). Two skeletons' feet differ in shape (an ankle a
  // sole's height up, a toe joint at the ball or the tip) and their rest poses need not stand
  // alike (CMU's rest feet point up): scaling the hips alone leaves the feet centimetres off.
  bool ground_feet = true;
};

// `clip` (on source.skeleton) on target.skeleton, frame for frame at the clip's rate. Target
// followers (Character::followers) ride on their joints; the result then carries per-joint
// translations.
// InvalidArgument for a clip not on the source's skeleton; DataError when a rest pose is
// degenerate (hips and head at one point, no left-right extent). A bone of no length (a chain
// that ends at its joint) turns as the source's does, without lining up rest directions.
StatusOr<rig::Clip> RetargetClip(const rig::Clip& clip, const Character& source, const Character& target,
                                 const RetargetOptions& options = {});

// Where `role` is in `world` (the character's world transforms for some pose): its joint's
// origin, or the End Site below it.
Eigen::Vector3d RolePosition(const Character& character, const std::vector<Eigen::Isometry3d>& world, rig::BoneRole role);

// The head top above the lowest foot point at rest, along the canonical up; 1 when degenerate.
double StandingHeight(const Character& character);

// World -> canonical (rows: the subject's left, up, forward) from the rest pose, snapped to
// the file's axes when within 30 degrees of them; identity for a degenerate rest pose.
Eigen::Matrix3d CanonicalAxes(const Character& character);

// The hips' height above the lowest foot point at rest, in the skeleton's units.
double HipHeight(const Character& character);

}  // namespace geomocap::retarget

namespace geomocap::retarget {

// A bone map found from the joints' names and the hierarchy, for skeletons without a map file
// ("--map auto"): sides spelled Left/Right, L/R, .L/.R, _l/_r, l/r prefixes (CMU's lhumerus);
// parts by their usual words (hips/pelvis, spine/abdomen/chest, neck, head, clavicle/shoulder,
// upperarm/arm/humerus, forearm/lowerarm/radius, hand/wrist, upleg/thigh/femur, leg/shin/calf/
// tibia, foot/ankle, toe); roles no word names (CesiumMan's arm_joint_L_4, _3, _2) by their
// place along the limb's chain; the chest where the two arms meet, the spine below it, the
// tips at the chains' ends. NotFound listing every role it could not place.
StatusOr<rig::BoneMap> AutoBoneMap(const rig::Skeleton& skeleton);

// "role        joint" lines, one a role ("left_hand_tip  LeftHandMiddle3 (end site)"), for the
// user to check.
std::string FormatBoneMap(const rig::Skeleton& skeleton, const rig::ResolvedBoneMap& roles);

// IK helper feet: a side's foot bone outside its leg's chain (a child of the root, not of the
// shin, as RobotExpressive's Foot.L/R: IK targets in the file's source) whose leg ends at the
// knee (a shin with no child and no End Site). Each such shin gets an End Site at the foot's
// rest position (the shin's end, where the ankle is: AutoBoneMap then maps ankle and toe to it
// instead of to the knee), and the foot becomes a follower of the shin. `rest`: the skeleton's
// rest pose (its local rotations; identity when empty). Returns the followers.
std::vector<Follower> AttachIkFeet(rig::Skeleton* skeleton, const rig::Pose& rest);

}  // namespace geomocap::retarget

namespace geomocap::retarget {

// Foot contacts and foot locking (no foot skating): a foot is in contact while its toe is near
// the ground (the plane through the origin) and nearly still, for a few frames at least;
// during the source's contacts the target's toes are pinned where they were when the contact
// began, by two-bone IK on hip, knee and ankle (the knee bending in the plane it bends in, the
// foot keeping its world orientation), blended in before the contact and out after.
// Hands, on request, the same way: a hand tip held still (on a rail, a table, another hand)
// for a few frames is pinned by two-bone IK on shoulder, elbow and wrist.
struct FootLockOptions {
  double height_fraction = 0.04;  // contact: the toe within this share of the standing height above the ground
  double speed_fraction = 0.15;   // ... moving slower than this share of the height per second
  double hand_speed_fraction = 0.05;  // a hand: its tip slower than this share of the height per second, at any height
  int min_frames = 4;             // ... for this many frames or more
  int blend_frames = 3;           // the lock's weight ramps over this many frames before and after
};

struct Contact {
  int side = 0;  // 0 left, 1 right
  int begin = 0, end = 0;  // frames [begin, end)
  bool hand = false;       // a hand held still, not a foot on the ground
};

// The contacts of `clip` (on `character`), both feet, in frame order per foot.
std::vector<Contact> DetectFootContacts(const rig::Clip& clip, const Character& character, const FootLockOptions& options = {});
// The same for the hands (Contact::hand set).
std::vector<Contact> DetectHandContacts(const rig::Clip& clip, const Character& character, const FootLockOptions& options = {});

// Pins `retargeted`'s (on target.skeleton) toes, or hand tips, during `contacts` (frames of the
// same clip). Frames where the target's limb cannot reach the pin keep it as far as it reaches.
void LockContacts(const std::vector<Contact>& contacts, const Character& target, const FootLockOptions& options, rig::Clip* retargeted);

}  // namespace geomocap::retarget
