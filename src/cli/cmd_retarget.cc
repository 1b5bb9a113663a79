// geomocap retarget: a clip (BVH, FBX, Collada, or a glTF/GLB/VRMA animation) played by another
// skeleton (a BVH's, an FBX's, or a glTF/VRM avatar's, which comes back as the avatar with the
// new animation added).
// geomocap rig inspect: a skeleton's tree, rest pose and automatic bone map, to check a file
// before retargeting with it.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "common.h"
#include "output_set.h"
#include "geomocap/evaluation/retarget_eval.h"
#include "geomocap/pipeline/retarget_files.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::cli {
namespace {

struct RetargetArgs {
  std::string source, target, out;
  std::string map = "auto", source_map = "auto";
  int animation = 0;
  bool no_root_scale = false;
  bool no_ground = false;
  bool replace_clips = false;
  std::string name;
  bool foot_lock = false;
  bool hand_lock = false;
  bool eval = false;
  bool quiet = false;
};

int Fail(const char* command, const Status& s) { return cli::Fail(command, s); }

void PrintMapping(const pipeline::CharacterFile& f) {
  std::fprintf(stderr, "%s: %d joints, bone map %s:\n%s", f.path.string().c_str(), f.character.skeleton.num_joints(),
               f.auto_mapped ? "found automatically" : "from the map file",
               retarget::FormatBoneMap(f.character.skeleton, f.character.roles).c_str());
  for (const std::string& w : f.warnings) std::fprintf(stderr, "%s: note: %s\n", f.path.string().c_str(), w.c_str());
}

int RunRetarget(const RetargetArgs& args) {
  // The output checked before anything is read: never the source, the target or a map (a
  // retarget onto itself would otherwise replace the file it reads), never a device.
  OutputSet outputs;
  for (const std::string& input : {args.source, args.target, args.map, args.source_map}) outputs.AddInput(input);
  ExternalOutput* out = outputs.AddExternal(args.out, "--out");
  if (Status s = outputs.Open(); !s.ok()) return Fail("retarget", s);
  auto source = pipeline::LoadCharacterFile(args.source, args.source_map, args.animation);
  if (!source.ok()) return Fail("retarget", source.status());
  auto target = pipeline::LoadCharacterFile(args.target, args.map);
  if (!target.ok()) return Fail("retarget", target.status());
  if (!args.quiet) {
    PrintMapping(*source);
    PrintMapping(*target);
  }
  pipeline::RetargetFilesOptions options;
  options.retarget.scale_root_motion = !args.no_root_scale;
  options.retarget.ground_feet = !args.no_ground;
  options.animation_name = args.name;
  options.existing_clips = args.replace_clips ? exporters::ExistingClips::kReplace : exporters::ExistingClips::kKeep;
  options.foot_lock = args.foot_lock;
  options.hand_lock = args.hand_lock;
  rig::Clip clip;
  if (Status s = pipeline::WriteRetargeted(*source, *target, out->temp, options, &clip); !s.ok()) {
    return Fail("retarget", NamingDestination(s, *out));
  }
  out->written = true;
  if (Status s = outputs.Commit(); !s.ok()) return Fail("retarget", s);
  if (!args.quiet) {
    const bool glb = std::filesystem::path(args.out).extension() == ".glb";
    std::fprintf(stderr, "retarget: %d frames at %.2f fps, hip heights %.3f -> %.3f -> %s%s\n", clip.num_frames(), clip.frame_rate_hz(),
                 retarget::HipHeight(source->character), retarget::HipHeight(target->character), args.out.c_str(),
                 glb ? (" (animation '" + pipeline::RetargetedAnimationName(*source, options) + "', the first" +
                        (args.replace_clips ? " and only one)" : "; the avatar's own after it)"))
                           .c_str()
                     : "");
  }
  if (args.eval) {
    auto e = pipeline::EvaluateRetarget(source->clip, source->character, clip, target->character);
    if (!e.ok()) return Fail("retarget", e.status());
    std::printf("| source | target | frames | end effectors median / p90 / max (%% height) | bone directions median / p90 / max (deg), worst bone median | contacts | feet above the floor in contacts median / max (cm) | foot slide source / target median, target max (cm) | flipped frames |\n");
    std::printf("| --- | --- | ---: | --- | --- | ---: | --- | --- | ---: |\n");
    std::printf("| %s | %s | %d | %.2f / %.2f / %.2f | %.1f / %.1f / %.1f, %s %.1f | %d | %.1f / %.1f | %.1f / %.1f, %.1f | %.1f %% |\n",
                std::filesystem::path(args.source).filename().c_str(), std::filesystem::path(args.target).filename().c_str(), e->frames,
                e->effector_median_pct, e->effector_p90_pct, e->effector_max_pct, e->direction_median_deg, e->direction_p90_deg,
                e->direction_max_deg, e->worst_bone.c_str(), e->worst_bone_median_deg, e->contacts, e->foot_height_median_cm,
                e->foot_height_max_cm, e->source_slide_median_cm, e->target_slide_median_cm, e->target_slide_max_cm, 100 * e->flipped_frames_share);
  }
  return kExitOk;
}

int RunInspect(const std::string& file, const std::string& map) {
  auto f = pipeline::LoadCharacterFile(file, map);
  if (!f.ok()) return Fail("rig inspect", f.status());
  const rig::Skeleton& s = f->character.skeleton;
  std::vector<Eigen::Isometry3d> world(s.joints.size());
  rig::ComputeWorldTransforms(s, f->character.rest, world);
  std::printf("%s: %d joints; %s\nskeleton (rest pose world positions, file units):\n", file.c_str(), s.num_joints(),
              f->animated ? (std::to_string(f->clip.num_frames()) + " frames at " + std::to_string(f->clip.frame_rate_hz()) + " fps").c_str()
                          : "no animation");
  for (size_t j = 0; j < s.joints.size(); ++j) {
    int depth = 0;
    for (int p = s.joints[j].parent; p >= 0; p = s.joints[static_cast<size_t>(p)].parent) ++depth;
    const Eigen::Vector3d p = world[j].translation();
    std::printf("  %*s%-*s %9.4f %9.4f %9.4f%s\n", 2 * depth, "", std::max(1, 32 - 2 * depth), s.joints[j].name.c_str(), p.x(), p.y(), p.z(),
                s.joints[j].end_site ? "  (end site)" : "");
  }
  std::printf("bone map (%s):\n%s", f->auto_mapped ? "found automatically" : "from the map file",
              retarget::FormatBoneMap(s, f->character.roles).c_str());
  std::printf("hip height above the feet: %.4f\n", retarget::HipHeight(f->character));
  for (const std::string& w : f->warnings) std::printf("note: %s\n", w.c_str());
  return kExitOk;
}

}  // namespace

void AddRetargetCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<RetargetArgs>();
  CLI::App* cmd = app.add_subcommand("retarget", "Play a clip on another skeleton (BVH, FBX, Collada, or a glTF/GLB/VRM avatar)");
  cmd->add_option("--source", args->source, "The clip: a .bvh, .fbx or .dae, or a .glb/.gltf/.vrma's animation")->required();
  cmd->add_option("--target", args->target, "The skeleton to play it: a .bvh, .fbx or .dae, or a .glb/.gltf/.vrm avatar")->required();
  cmd->add_option("--out", args->out, ".bvh (the target skeleton) or .glb (the target avatar with the clip added as its first animation)")->required();
  cmd->add_option("--name", args->name, "With a .glb: the new animation's name (default: the source clip's, else its file name)");
  cmd->add_flag("--replace-clips", args->replace_clips, "With a .glb: drop the avatar's own animations, the new clip the only one");
  cmd->add_option("--map", args->map, "The target's bone map (rigs/maps/*.json) or auto")->capture_default_str();
  cmd->add_option("--source-map", args->source_map, "The source's bone map or auto")->capture_default_str();
  cmd->add_option("--animation", args->animation, "Which of the source glTF's animations")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_flag("--foot-lock", args->foot_lock,
                "Pin the feet while the source's feet are on the ground and still (two-bone IK on the target's legs): no foot skating");
  cmd->add_flag("--hand-lock", args->hand_lock,
                "Pin the hands too while the source's hands are held still (on a rail, a table): two-bone IK on the target's arms");
  cmd->add_flag("--no-root-scale", args->no_root_scale, "Keep the hips' travel as the source's, not scaled by the hip heights");
  cmd->add_flag("--no-ground", args->no_ground,
                "Keep the hips' height as scaled, without moving the clip so that the target's feet are as high as the source's in "
                "its foot contacts");
  cmd->add_flag("--eval", args->eval,
                "Print how well the result keeps the source's motion (end effectors in % of height, bone directions in degrees, "
                "feet above the floor and foot sliding during contacts, flipped bones) as a Markdown table row");
  cmd->add_flag("-q,--quiet", args->quiet, "No mapping or summary on stderr");
  cmd->callback([args, runner] { *runner = [args] { return RunRetarget(*args); }; });

  auto file = std::make_shared<std::string>();
  auto map = std::make_shared<std::string>("auto");
  CLI::App* rig_cmd = app.add_subcommand("rig", "Skeleton files");
  rig_cmd->require_subcommand(1);
  CLI::App* inspect = rig_cmd->add_subcommand("inspect", "Print a skeleton's tree, rest pose and bone map");
  inspect->add_option("file", *file, "A .bvh, .glb, .gltf, .vrm, .vrma, .fbx or .dae")->required();
  inspect->add_option("--map", *map, "A bone map file, or auto")->capture_default_str();
  inspect->callback([file, map, runner] { *runner = [file, map] { return RunInspect(*file, *map); }; });
}

}  // namespace geomocap::cli
