// capture's FBX and Collada files and what it tells about every clip file's axes and unit:
// the writers the capture command calls beside its BVH and GLB (the same clip, the same
// skeleton, exporters/export_skeleton.h).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "capture_command.h"
#include "output_set.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/core/status.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/pipeline/capture.h"
#include "geomocap/rig/pose.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::cli {

// The FBX (written by us) and the Collada (assimp writes it into the set's temporary), checked,
// opened and committed with the capture's other outputs (OutputSet).
class SceneOutputs {
 public:
  // The names' extensions, --tpose with a BVH to hold it, and, with a rig file as the target,
  // that there is nothing to write (they hold our rig, not a retargeted one). Usage errors,
  // before any work.
  static Status CheckUsage(const CaptureArgs& args, bool rig_target);
  // Declares them in `set` (before its Open()).
  void Add(const CaptureArgs& args, OutputSet* set);
  // The clip in the preset's unit (FBX), metres (Collada), the rig's roles naming the joints.
  Status Write(const exporters::TargetPreset& preset, const rig::BoneMap& map, const rig::Clip& clip);

 private:
  AtomicFile* fbx_ = nullptr;
  ExternalOutput* dae_ = nullptr;
};

// Every clip file of `args` as the report lists it: the format, axes, unit and the tool.
std::vector<pipeline::CaptureOutput> DescribeCaptureOutputs(const CaptureArgs& args, const exporters::TargetPreset* preset);

// The lines stderr gets about them: "capture: clip.bvh: BVH for Blender's importer, +Y up,
// facing +Z, in metres (...)", the FBX's timeline at the clip's rate.
std::string FormatCaptureOutputs(const std::vector<pipeline::CaptureOutput>& outputs, double fps);

}  // namespace geomocap::cli
