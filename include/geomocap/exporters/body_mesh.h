// A body for a skeleton that has none: one capsule per bone, skinned to the skeleton by bone
// proximity, so that every glTF viewer (and any tool that shows skinned meshes, not bones)
// shows a person moving.
//
// Built in the skeleton's rest pose (every rotation identity: the T-pose for the vitruvian
// rig), in the skeleton's units. A bone is the segment from a joint to each child, and to its
// End Site; the joint drives it. Radii follow the bone's role when a bone map is given
// (trunk, head, limbs, in fractions of the standing height), else a fraction of the bone's
// length. Each vertex takes the 4 joints whose bones are nearest, relative to their radii,
// weighted by the inverse fourth power of that distance: a vertex near an elbow is shared by
// the upper arm and the forearm, one mid-forearm belongs to the forearm alone.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geomocap/rig/rig_json.h"
#include "geomocap/rig/skeleton.h"

namespace geomocap::exporters {

struct BodyMeshOptions {
  int sides = 12;            // vertices around a capsule, >= 3
  int rings = 4;             // latitude rings per hemispherical end, >= 1
  double min_weight = 0.02;  // a joint's share below this is dropped (and the rest renormalised)
};

struct BodyMesh {
  std::vector<Eigen::Vector3f> positions;  // rest pose, skeleton units
  std::vector<Eigen::Vector3f> normals;    // unit
  std::vector<std::array<std::uint16_t, 4>> joints;  // joint indices; unused slots 0 with weight 0
  std::vector<std::array<float, 4>> weights;         // >= 0, each vertex's sum 1 (in float)
  std::vector<std::uint32_t> indices;                // triangles, counter-clockwise from outside
  Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();  // of positions
};

// Empty (no vertices) for a skeleton without a bone longer than 1e-6 of its size. `map` may
// be null. Expects a skeleton that passed Validate().
BodyMesh MakeCapsuleBody(const rig::Skeleton& skeleton, const rig::BoneMap* map, const BodyMeshOptions& options = {});

}  // namespace geomocap::exporters
