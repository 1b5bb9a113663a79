// Clips the exporter tests write and read back: the vitruvian rig (in metres) moving through
// its joint limits, and a clip scaled to metres.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geomocap/exporters/export_skeleton.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::exporters::test_clips {

// rigs/vitruvian.json for a 1.75 m subject.
rig::RigDefinition Vitruvian();
// rigs/maps/vitruvian.json.
rig::BoneMap VitruvianMap();
// A smooth motion within the rig's limits: every joint swinging through 90 % of its range,
// the root walking forward and turning round.
rig::Clip Motion(const rig::RigDefinition& rig, int frames, unsigned seed);
// Every offset, End Site and translation times `factor`.
void Scale(rig::Clip* clip, double factor);

// Every joint of `skeleton` (the export skeleton of `clip`'s), named as written, at its world
// position in `pose` (the clip's forward kinematics; an End Site leaf at its End Site).
std::vector<std::pair<std::string, Eigen::Vector3d>> ExportedPositions(const ExportSkeleton& skeleton, const rig::Clip& clip,
                                                                        const rig::Pose& pose);

}  // namespace geomocap::exporters::test_clips
