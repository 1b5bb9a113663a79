// geomocap track3d: a frontal and a lateral mask sequence (two orthogonal, uncalibrated,
// synchronised cameras; thesis 4.1) -> 3D crucial points per frame, fused and tracked in 3D;
// optionally the vitruvian rig posed on them (3D IK), every joint per frame. Without a lateral
// view, one camera: the points' depth is 0 and the pose's depth comes from the body model.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>
#include <string>

#include "commands.h"
#include "common.h"
#include "output_set.h"
#include "geomocap/core/progress.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/exporters/assimp_writer.h"
#include "geomocap/exporters/bvh_writer.h"
#include "geomocap/exporters/confidence_csv.h"
#include "geomocap/exporters/fbx_writer.h"
#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/pipeline/pose3d.h"
#include "geomocap/pipeline/track3d.h"
#include "geomocap/rig/rig_json.h"
#include "interrupt.h"
#include "mask_run.h"

namespace geomocap::cli {
namespace {

struct Track3dArgs {
  std::string front, side, out;
  std::string pose3d;  // joints CSV of the posed rig
  std::string rig = (std::filesystem::path(DefaultRigsDir()) / "vitruvian.json").string();
  std::string rig_map = (std::filesystem::path(DefaultRigsDir()) / "maps" / "vitruvian.json").string();
  std::string limits;  // a joint-limit table swapped into the rig
  std::string bvh;     // the posed rig as a BVH clip
  std::string glb;     // ... as a glTF: .glb, or .gltf with a .bin beside it
  std::string confidence;  // per-joint confidence CSV
  std::string dae, fbx;    // ... as Collada, as binary FBX
  double reduce_keys_deg = 0;
  std::string target = "blender";
  std::string up, forward;  // override the preset's
  std::string unit;         // "m" or "cm": override the preset's
  std::string order = "ZXY";
  double fps = 30;
  bool tpose = false;
  int proportion_frames = pipeline::Pose3dOptions{}.proportion_frames;
  std::string front_profile = "biped_standing";
  std::string side_profile = "biped_standing";
  std::string profiles_dir = DefaultProfilesDir();
  double height_m = 0;
  double y_tolerance = fusion::FusionOptions{}.y_tolerance;
  double max_jump = fusion::Tracker3dOptions{}.max_jump;
  int hold = fusion::Tracker3dOptions{}.hold_frames;
  std::string view_scale;
  bool quiet = false;
};

int Fail(const Status& s) { return cli::Fail("track3d", s); }

// The BVH export options from the target preset and its overrides.
Status BvhOptions(const Track3dArgs& args, exporters::BvhExportOptions* o) {
  const exporters::TargetPreset* preset = exporters::FindTargetPreset(args.target);
  if (preset == nullptr) return InvalidArgumentError("--target: unknown preset '" + args.target + "' (" + exporters::TargetPresetNames() + ")");
  exporters::ApplyPreset(*preset, o);
  if (!args.up.empty() && !exporters::ParseAxis(args.up, &o->axes.up)) return InvalidArgumentError("--up: expected +X, -X, +Y, -Y, +Z or -Z");
  if (!args.forward.empty() && !exporters::ParseAxis(args.forward, &o->axes.forward)) {
    return InvalidArgumentError("--forward: expected +X, -X, +Y, -Y, +Z or -Z");
  }
  if (std::abs(o->axes.up.dot(o->axes.forward)) > 1e-9) return InvalidArgumentError("--up and --forward must be perpendicular");
  if (!args.unit.empty()) o->axes.units_per_metre = args.unit == "cm" ? 100 : 1;
  if (!rig::ParseRotationOrder(args.order, &o->order)) return InvalidArgumentError("--order: expected XYZ, XZY, YXZ, YZX, ZXY or ZYX");
  o->tpose_first_frame = args.tpose;
  return Status::Ok();
}

int RunTrack3d(const Track3dArgs& args) {
  pipeline::Track3dOptions options;
  auto fp = pipeline::FindProfile(args.front_profile, args.profiles_dir);
  if (!fp.ok()) return Fail(fp.status());
  auto sp = pipeline::FindProfile(args.side_profile, args.profiles_dir);
  if (!sp.ok()) return Fail(sp.status());
  options.front.tracker.profile = *fp;
  options.side.tracker.profile = *sp;
  options.fusion.y_tolerance = args.y_tolerance;
  options.tracker.max_jump = args.max_jump;
  options.tracker.hold_frames = args.hold;
  pipeline::ParseViewScale(args.view_scale, &options.scale);
  pipeline::Track3dRunner runner(options);
  if (Status s = runner.Validate(); !s.ok()) return Fail(s);

  // The clip's options, checked before any work.
  const bool clip_out = !args.bvh.empty() || !args.glb.empty() || !args.confidence.empty() || !args.dae.empty() || !args.fbx.empty();
  exporters::BvhExportOptions bvh;
  exporters::GltfExportOptions gltf;
  rig::BoneMap bvh_map;
  if (clip_out) {
    if (Status s = BvhOptions(args, &bvh); !s.ok()) return Fail(s);
    auto map = rig::LoadBoneMapJson(args.rig_map);
    if (!map.ok()) return Fail(map.status());
    bvh_map = std::move(*map);
    bvh.map = gltf.map = &bvh_map;
    gltf.rotation_tolerance_deg = args.reduce_keys_deg;
    // A millimetre of root travel is below what the tracked points resolve.
    gltf.translation_tolerance_m = args.reduce_keys_deg > 0 ? 0.001 : 0;
  }
  std::filesystem::path gltf_bin;  // the .bin beside a .gltf
  if (!args.glb.empty()) {
    std::string ext = std::filesystem::path(args.glb).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".glb" && ext != ".gltf") return Fail(InvalidArgumentError("--glb " + args.glb + ": the name must end in .glb or .gltf"));
    if (ext == ".gltf") gltf_bin = std::filesystem::path(args.glb).replace_extension(".bin");
  }
  for (const auto& [flag, path, want] : {std::tuple{"--dae", args.dae, ".dae"}, {"--fbx", args.fbx, ".fbx"}}) {
    if (path.empty()) continue;
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != want) return Fail(InvalidArgumentError(std::string(flag) + " " + path + ": the name must end in " + want));
  }
  // Every output checked and opened before any work, committed together at the end (the .bin
  // before its .gltf, so a .gltf never names a .bin that is not there); assimp writes its
  // scenes into the set's temporaries.
  MaskRun run;
  if (Status s = ListMaskRun(args.front, args.out, "", &run); !s.ok()) return Fail(s);
  run.outputs.AddInput(args.side);
  for (const std::string& input : {args.rig, args.rig_map, args.limits, args.front_profile, args.side_profile}) run.outputs.AddInput(input);
  AtomicFile* pose_csv = run.outputs.AddFile(args.pose3d, "--pose3d");
  AtomicFile* bvh_file = run.outputs.AddFile(args.bvh, "--bvh");
  AtomicFile* bin_file = run.outputs.AddFile(gltf_bin, "--glb (its .bin)");
  AtomicFile* gltf_file = run.outputs.AddFile(args.glb, "--glb");
  AtomicFile* confidence_file = run.outputs.AddFile(args.confidence, "--confidence");
  AtomicFile* fbx_file = run.outputs.AddFile(args.fbx, "--fbx");
  // assimp writes the Collada itself, into the set's temporary.
  std::vector<ExternalOutput*> scenes;
  if (ExternalOutput* scene = run.outputs.AddExternal(args.dae, "--dae")) scenes.push_back(scene);
  // The rig posed on the points, when asked for.
  std::optional<pipeline::Pose3dRunner> poser;
  std::vector<pipeline::PoseFrame> clip_poses;  // kept for the clip's files
  if (!args.pose3d.empty() || clip_out) {
    auto rig = rig::LoadRigJson(args.rig);
    if (!rig.ok()) return Fail(rig.status());
    if (!args.limits.empty()) {
      if (Status s = rig::ApplyLimitsJsonFile(args.limits, &*rig); !s.ok()) return Fail(s);
    }
    auto map = rig::LoadBoneMapJson(args.rig_map);
    if (!map.ok()) return Fail(map.status());
    pipeline::Pose3dOptions po;
    po.solver.cancelled = [] { return Interrupted(); };  // long IK solves stop inside the frame
    po.height_m = args.height_m > 0 ? args.height_m : po.height_m;
    po.one_camera = args.side.empty();
    po.proportion_frames = args.proportion_frames;
    auto created = pipeline::Pose3dRunner::Create(*rig, *map, po);
    if (!created.ok()) return Fail(created.status());
    poser.emplace(std::move(*created));
  }
  if (Status s = run.Open(pipeline::kPoints3dCsvHeader); !s.ok()) return Fail(s);
  if (pose_csv != nullptr) pose_csv->Write(std::string(pipeline::kJoints3dCsvHeader) + "\n");
  media::MaskSequence& front = *run.sequence;
  std::optional<media::MaskSequence> side;
  if (!args.side.empty()) {
    auto side_files = media::ListImageFiles(args.side);
    if (!side_files.ok()) return Fail(side_files.status());
    side.emplace(std::move(*side_files));
    if (front.size() != side->size()) {
      return Fail(DataError("the views differ in length: " + std::to_string(front.size()) + " front masks ('" + args.front + "'), " +
                            std::to_string(side->size()) + " side masks ('" + args.side + "'); they must be synchronised"));
    }
  }
  std::vector<pipeline::PoseFrame> ready;
  double worst_residual = 0;
  auto write_poses = [&] {
    std::string rows;
    for (pipeline::PoseFrame& p : ready) {
      if (!args.pose3d.empty()) pipeline::AppendJoints3dRows(poser->skeleton(), p, &rows);
      worst_residual = std::max(worst_residual, p.residual_m);
      if (clip_out) clip_poses.push_back(std::move(p));
    }
    if (!args.pose3d.empty()) pose_csv->Write(rows);
    ready.clear();
  };
  Progress progress("track3d", static_cast<long>(front.size()), args.quiet);
  cv::Mat fm, sm;
  fusion::TrackedFrame3d points;
  std::string text;
  long both = 0, one = 0, held = 0, key_frames = 0;
  for (size_t i = 0; i < front.size(); ++i) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ngeomocap track3d: interrupted after %zu frames; no output written\n", i);
      return kExitInterrupted;
    }
    if (Status s = front.Read(i, &fm); !s.ok()) return Fail(s);
    if (side) {
      if (Status s = side->Read(i, &sm); !s.ok()) return Fail(s);
    }
    if (Status s = runner.Run(fm, side ? sm : cv::Mat(), static_cast<int>(i), &points); !s.ok()) {
      return Fail(s.WithContext("frame " + std::to_string(i) + " ('" + front.path(i).string() + (side ? "', '" + side->path(i).string() : "") + "'): "));
    }
    if (poser) {
      if (Status s = poser->Push(static_cast<int>(i), points, &ready); !s.ok()) return Fail(s);
      write_poses();
    }
    for (const auto& p : points.points) {
      if (!p) continue;
      both += p->source == fusion::Source::kBothViews ? 1 : 0;
      one += p->source == fusion::Source::kFrontOnly || p->source == fusion::Source::kSideOnly ? 1 : 0;
      held += p->source == fusion::Source::kHeld ? 1 : 0;
    }
    key_frames += points.key_frame ? 1 : 0;
    text.clear();
    pipeline::AppendPoints3dRows(static_cast<int>(i), points, args.height_m, &text);
    run.csv->Write(text);
    progress.Update(static_cast<long>(i + 1));
  }
  if (poser) {
    if (Status s = poser->Finish(&ready); !s.ok()) return Fail(s);
    write_poses();
    const rig::Clip clip = pipeline::MakeClip(poser->skeleton(), clip_poses, 1.0 / args.fps);
    if (!args.bvh.empty()) {
      auto bvh_text = exporters::FormatBvh(clip, bvh);
      if (!bvh_text.ok()) return Fail(bvh_text.status());
      bvh_file->Write(*bvh_text);
    }
    if (!args.glb.empty()) {
      const bool glb = gltf_bin.empty();
      auto file = exporters::FormatGltf(clip, gltf, glb ? exporters::GltfContainer::kGlb : exporters::GltfContainer::kGltf,
                                        gltf_bin.filename().string());
      if (!file.ok()) return Fail(file.status());
      gltf_file->Write(file->main);
      if (!glb) bin_file->Write(file->bin);
    }
    if (!args.confidence.empty()) {
      auto csv = exporters::FormatConfidenceCsv(clip, exporters::ExportJointNames(clip.skeleton, gltf.names, gltf.map, true));
      if (!csv.ok()) return Fail(csv.status());
      confidence_file->Write(*csv);
    }
    if (!args.fbx.empty()) {
      exporters::FbxExportOptions fbx;
      fbx.map = &bvh_map;
      fbx.units_per_metre = bvh.axes.units_per_metre;
      auto bytes = exporters::FormatFbx(clip, fbx);
      if (!bytes.ok()) return Fail(bytes.status());
      fbx_file->Write(*bytes);
    }
    exporters::AssimpExportOptions scene;
    scene.map = &bvh_map;
    for (ExternalOutput* file : scenes) {
      if (Status s = exporters::WriteAssimpScene(file->temp, clip, scene); !s.ok()) return Fail(NamingDestination(s, *file));
      file->written = true;
    }
  }
  // Every output or none: one whose commit fails (a full disk) takes back those committed.
  if (Status s = run.outputs.Commit(); !s.ok()) return Fail(s);
  progress.Finish(static_cast<long>(front.size()));
  if (!args.quiet) {
    std::fprintf(stderr, "track3d: %zu frames: %ld points from both views, %ld from one, %ld held; %ld key frames -> %s\n",
                 front.size(), both, one, held, key_frames, args.out.c_str());
    if (poser) {
      const pipeline::BodyProportions& p = poser->proportions();
      std::string written;
      for (const std::string& path : {args.pose3d, args.bvh, args.glb, args.confidence, args.dae, args.fbx}) {
        if (!path.empty()) written += (written.empty() ? "" : ", ") + path;
      }
      std::fprintf(stderr, "track3d: rig posed (%s): proportions arms %.3f, legs %.3f, trunk %.3f; worst target miss %.1f cm -> %s\n",
                   args.side.empty() ? "one camera" : "two views", p.arms, p.legs, p.trunk, 100 * worst_residual, written.c_str());
    }
  }
  return kExitOk;
}

}  // namespace

void AddViewScaleOption(CLI::App* cmd, std::string* value) {
  *value = pipeline::ViewScaleName(pipeline::Track3dOptions{}.scale);
  cmd->add_option("--view-scale", *value,
                  "Two views: what each is normalised by: head (the head point's height above the soles), standing (the "
                  "first 10 frames' silhouette height) or silhouette (each frame's own, as thesis 4.1)")
      ->check(CLI::IsMember({"head", "standing", "silhouette"}))
      ->capture_default_str();
}

void AddTrack3dCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<Track3dArgs>();
  CLI::App* cmd = app.add_subcommand("track3d", "3D crucial points from a frontal and a lateral mask sequence (thesis 4.1)");
  cmd->add_option("--front", args->front, "Masks of the frontal view: a directory, a glob or one file")->required();
  cmd->add_option("--side", args->side,
                  "Masks of the lateral view (camera on the subject's left), frame for frame; without it, one camera: depth 0");
  cmd->add_option("--out", args->out, "Output CSV: frame,label,x,y,z,source")->required();
  cmd->add_option("--pose3d", args->pose3d,
                  "Also pose the rig on the points (3D IK within its joint limits): CSV frame,joint,x,y,z in metres");
  cmd->add_option("--bvh", args->bvh, "Also write the posed rig as a BVH clip (atomically, at the end)");
  cmd->add_option("--glb", args->glb,
                  "Also write the posed rig as glTF 2.0 with a skinned body: a .glb, or a .gltf with its .bin beside it "
                  "(metres, Y up, facing +Z; any glTF viewer plays it)");
  cmd->add_option("--confidence", args->confidence,
                  "Also write each frame's per-joint confidence as CSV (1 both views, 0.5 one view, 0.2 held, 0 not seen; "
                  "the GLB keeps it in its animation's extras too)");
  cmd->add_option("--dae", args->dae, "Also write the posed rig and its body as Collada (.dae), through assimp");
  cmd->add_option("--fbx", args->fbx,
                  "Also write the posed rig and its body as binary FBX 7.4 (.fbx; Blender, Unity, Unreal, Maya, three.js), Y up, "
                  "in the --target preset's unit");
  cmd->add_option("--reduce-keys", args->reduce_keys_deg,
                  "With --glb: drop the keys that interpolation reproduces within this many degrees (and 1 mm of root travel); "
                  "0 keeps every frame")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--target", args->target,
                  "With --bvh: the tool the file is for, which fixes up axis, facing, unit and bone names: " +
                      exporters::TargetPresetNames() + " (docs/EXPORT.md)")
      ->capture_default_str();
  cmd->add_option("--up", args->up, "With --bvh: the file's up axis (+X ... -Z), instead of the preset's");
  cmd->add_option("--forward", args->forward, "With --bvh: the direction the subject faces in the file, instead of the preset's");
  cmd->add_option("--unit", args->unit, "With --bvh: m or cm, instead of the preset's")->check(CLI::IsMember({"m", "cm"}));
  cmd->add_option("--order", args->order, "With --bvh: the rotation order of every joint's channels")->capture_default_str();
  cmd->add_option("--fps", args->fps, "With --bvh: the frame rate of the masks")->check(CLI::Range(0.1, 1000.0))->capture_default_str();
  cmd->add_flag("--tpose", args->tpose, "With --bvh: frame 0 is the rest T-pose (for characterisation tools)");
  cmd->add_option("--rig", args->rig, "With --pose3d or a clip output: the rig file")->capture_default_str();
  cmd->add_option("--rig-map", args->rig_map, "With --pose3d or a clip output: the rig's bone map (its roles name the BVH's bones)")->capture_default_str();
  cmd->add_option("--limits", args->limits,
                  "With --pose3d or a clip output: a joint-limit table replacing the rig's limits for the joints it names (rigs/README.md)");
  cmd->add_option("--proportion-frames", args->proportion_frames,
                  "With --pose3d or a clip output: the first frames the limb proportions are fitted on (0: the rig's own)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--profile", args->front_profile, "Tracking profile of the frontal view")->capture_default_str();
  cmd->add_option("--side-profile", args->side_profile, "Tracking profile of the lateral view")->capture_default_str();
  cmd->add_option("--profiles-dir", args->profiles_dir, "Where profiles <name>.json live")->capture_default_str();
  cmd->add_option("--height", args->height_m,
                  "The subject's height in metres: point coordinates in metres (else in heights); the posed rig's height (default 1.75)")
      ->check(CLI::Range(0.0, 2.5));
  cmd->add_option("--y-tolerance", args->y_tolerance, "Normalised heights within which two views' points match")
      ->check(CLI::Range(0.001, 0.5))
      ->capture_default_str();
  cmd->add_option("--max-jump", args->max_jump, "3D tracking: the largest move per frame, in subject heights")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--hold", args->hold, "3D tracking: frames a point lost in both views keeps its last position")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  AddViewScaleOption(cmd, &args->view_scale);
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or summary on stderr");
  cmd->callback([args, runner] { *runner = [args] { return RunTrack3d(*args); }; });
}

}  // namespace geomocap::cli
