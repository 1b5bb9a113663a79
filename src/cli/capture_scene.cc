#include "capture_scene.h"

#include <cctype>
#include <cstdio>

#include "geomocap/exporters/assimp_writer.h"
#include "geomocap/exporters/fbx_writer.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The axes of the files whose frame is fixed: glTF's own, FBX's and Collada's as written.
const exporters::FileAxes kYUpMetres{};

pipeline::CaptureOutput Describe(const std::string& path, const char* format, const exporters::FileAxes& axes, const std::string& target) {
  return {path, format, exporters::AxisName(axes.up), exporters::AxisName(axes.forward), exporters::UnitName(axes.units_per_metre), target};
}

}  // namespace

Status SceneOutputs::CheckUsage(const CaptureArgs& args, bool rig_target) {
  if (!args.fbx.empty() && Lower(fs::path(args.fbx).extension().string()) != ".fbx") {
    return InvalidArgumentError("--fbx " + args.fbx + ": the name must end in .fbx");
  }
  if (!args.dae.empty() && Lower(fs::path(args.dae).extension().string()) != ".dae") {
    return InvalidArgumentError("--dae " + args.dae + ": the name must end in .dae");
  }
  if (args.tpose && args.bvh.empty()) return InvalidArgumentError("--tpose adds the rest pose to the BVH as its frame 0: give -o OUT.bvh");
  if (rig_target && (!args.fbx.empty() || !args.dae.empty() || args.tpose)) {
    return InvalidArgumentError("--fbx, --dae and --tpose write our rig under a preset; with --target " + args.target +
                                " (a rig file) give -o OUT.bvh or --glb OUT.glb");
  }
  return Status::Ok();
}

void SceneOutputs::Add(const CaptureArgs& args, OutputSet* set) {
  fbx_ = set->AddFile(args.fbx, "--fbx");
  dae_ = set->AddExternal(args.dae, "--dae");
}

Status SceneOutputs::Write(const exporters::TargetPreset& preset, const rig::BoneMap& map, const rig::Clip& clip) {
  if (fbx_ != nullptr) {
    exporters::FbxExportOptions o;
    o.map = &map;
    o.units_per_metre = preset.axes.units_per_metre;
    GEOMOCAP_ASSIGN_OR_RETURN(const std::string bytes, exporters::FormatFbx(clip, o));
    fbx_->Write(bytes);
  }
  if (dae_ != nullptr) {
    exporters::AssimpExportOptions o;
    o.map = &map;
    GEOMOCAP_RETURN_IF_ERROR(NamingDestination(exporters::WriteAssimpScene(dae_->temp, clip, o), *dae_));
    dae_->written = true;
  }
  return Status::Ok();
}

std::vector<pipeline::CaptureOutput> DescribeCaptureOutputs(const CaptureArgs& args, const exporters::TargetPreset* preset) {
  std::vector<pipeline::CaptureOutput> out;
  if (preset == nullptr) {
    // A rig file's own frame and unit, whatever they are: retargeting keeps them.
    for (const auto& [path, format] : {std::pair{args.bvh, "bvh"}, {args.glb, "glb"}}) {
      if (!path.empty()) out.push_back({path, format, "", "", "", ""});
    }
    return out;
  }
  const std::string tool = preset->name;
  if (!args.bvh.empty()) out.push_back(Describe(args.bvh, "bvh", preset->axes, tool));
  if (!args.glb.empty()) out.push_back(Describe(args.glb, "glb", kYUpMetres, tool));
  if (!args.fbx.empty()) {
    exporters::FileAxes fbx;
    fbx.units_per_metre = preset->axes.units_per_metre;
    out.push_back(Describe(args.fbx, "fbx", fbx, tool));
  }
  if (!args.dae.empty()) out.push_back(Describe(args.dae, "dae", kYUpMetres, tool));
  return out;
}

std::string FormatCaptureOutputs(const std::vector<pipeline::CaptureOutput>& outputs, double fps) {
  std::string text;
  char rate[64];
  std::snprintf(rate, sizeof rate, "%.4g fps", fps);
  for (const pipeline::CaptureOutput& o : outputs) {
    if (o.up.empty()) {
      text += "capture: " + o.path + ": the target rig's own axes and unit\n";
      continue;
    }
    exporters::FileAxes axes;
    exporters::ParseAxis(o.up, &axes.up);
    exporters::ParseAxis(o.forward, &axes.forward);
    axes.units_per_metre = o.unit == "cm" ? 100 : 1;
    std::string what = "capture: " + o.path + ": " + exporters::DescribeAxes(axes);
    if (o.format == "bvh") {
      const exporters::TargetPreset* preset = exporters::FindTargetPreset(o.target);
      what += " (the " + o.target + " preset" + (preset != nullptr ? std::string(": ") + preset->importer : std::string()) + ")";
    } else if (o.format == "fbx") {
      what += std::string(", its timeline at ") + rate + " (GlobalSettings: importers that read it, Blender's, set the scene's rate)";
    } else {
      what += std::string(", keys in seconds at ") + rate;
    }
    text += what + "\n";
  }
  return text;
}

}  // namespace geomocap::cli
