// geomocap synth: render a synthetic sequence (masks, ground truth, optional RGB and video).
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "geomocap/core/progress.h"
#include "geomocap/synth/sequence.h"
#include "interrupt.h"

namespace geomocap::cli {
namespace {

struct SynthArgs {
  std::string motion;
  std::string bvh;
  std::string map;
  std::string views = "front";
  std::string size = "320x240";
  std::string projection = "pinhole";
  std::string noise;
  std::string shape = "average";
  std::string clothing = "tight";
  double height_m = 1.75;
  double fps = 30;
  int frames = 0;
  int max_frames = 0;
  uint64_t seed = 0;
  int start_frame = 0;
  double yaw_deg = 0, pitch_deg = 0;
  double visibility_margin = synth::kDefaultVisibilityMargin;
  bool rgb = false;
  bool video = false;
  bool quiet = false;
  std::string out;
};

// "shadow=0.5,blocks=1" -> the strengths of the noise models.
Status ParseNoiseFlag(const std::string& text, synth::NoiseOptions* noise) {
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    double value = 1.0;
    if (eq != std::string::npos) {
      try {
        size_t used = 0;
        value = std::stod(item.substr(eq + 1), &used);
        if (used != item.size() - eq - 1) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        return InvalidArgumentError("--noise: '" + item + "': expected NAME=STRENGTH with a number in [0, 1]");
      }
    }
    if (!(value >= 0 && value <= 1)) return InvalidArgumentError("--noise: '" + item + "': strength outside [0, 1]");
    if (key == "shadow") {
      noise->shadow.strength = value;
    } else if (key == "blocks") {
      noise->blocks.strength = value;
    } else if (key == "speckle") {
      noise->speckle.strength = value;
    } else if (key == "fragment") {
      noise->fragment.strength = value;
    } else {
      return InvalidArgumentError("--noise: unknown model '" + key + "' (shadow, blocks, speckle, fragment)");
    }
  }
  return Status::Ok();
}

int RunSynth(const SynthArgs& a) {
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "geomocap synth: error: %s\n", s.message().c_str());
    return s.code() == StatusCode::kCancelled ? kExitInterrupted : kExitFailure;
  };
  synth::SequenceOptions o;
  o.rig_path = std::filesystem::path(DefaultRigsDir()) / "vitruvian.json";  // the installed data when installed
  if (a.motion.empty() == a.bvh.empty()) return fail(InvalidArgumentError("give exactly one of --motion and --bvh"));
  if (!a.motion.empty()) o.motion = a.motion;
  if (!a.bvh.empty()) {
    if (a.map.empty()) return fail(InvalidArgumentError("--bvh needs --map (a bone map such as rigs/maps/cmu.json)"));
    o.bvh_path = a.bvh;
    o.bone_map_path = a.map;
  }
  if (!synth::ParseViewSet(a.views, &o.views)) return fail(InvalidArgumentError("--view: '" + a.views + "' is not front, side or both"));
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(a.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 8192 || h > 8192) {
    return fail(InvalidArgumentError("--size: '" + a.size + "': expected WxH, each in [16, 8192]"));
  }
  o.camera.image_size = cv::Size(w, h);
  if (!synth::ParseProjection(a.projection, &o.camera.projection)) {
    return fail(InvalidArgumentError("--projection: '" + a.projection + "' is not pinhole or orthographic"));
  }
  if (!synth::ParseBodyShape(a.shape, &o.body.shape)) return fail(InvalidArgumentError("--shape: unknown body shape '" + a.shape + "'"));
  if (!synth::ParseClothing(a.clothing, &o.body.clothing)) return fail(InvalidArgumentError("--clothing: unknown clothing '" + a.clothing + "'"));
  o.body.height_m = a.height_m;
  o.frame_rate_hz = a.fps;
  o.num_frames = a.frames;
  o.max_frames = a.max_frames;
  o.seed = a.seed;
  o.start_frame = a.start_frame;
  o.yaw_deg = a.yaw_deg;
  o.pitch_deg = a.pitch_deg;
  o.visibility_margin = a.visibility_margin;
  o.rgb = a.rgb;
  o.video = a.video;
  if (!a.noise.empty()) {
    if (Status s = ParseNoiseFlag(a.noise, &o.noise); !s.ok()) return fail(s);
  }
  if (Status s = o.Validate(); !s.ok()) return fail(s);

  Progress progress("synth", 0, a.quiet);
  int total = 0;
  const Status s = synth::RenderSequence(o, a.out, [&](int done, int frames_total) {
    total = frames_total;
    progress.Update(done);
    return !Interrupted();
  });
  if (!s.ok()) return fail(s);
  progress.Finish(total);
  if (!a.quiet) std::fprintf(stderr, "synth: sequence in %s (preview.png, <view>/masks, <view>/truth.json)\n", a.out.c_str());
  return kExitOk;
}

}  // namespace

void AddSynthCommand(CLI::App& app, Runner* runner) {
  auto a = std::make_shared<SynthArgs>();
  CLI::App* cmd = app.add_subcommand("synth", "Render a synthetic sequence with exact ground truth (docs/GROUND_TRUTH.md)");
  cmd->add_option("--motion", a->motion, "Procedural motion: dodge, ballet, wave, jumping_jacks, walk, wheelchair");
  cmd->add_option("--bvh", a->bvh, "Motion from a BVH clip (needs --map)");
  cmd->add_option("--map", a->map, "Bone map of the BVH skeleton (rigs/maps/*.json)");
  cmd->add_option("--view", a->views, "front, side or both")->capture_default_str();
  cmd->add_option("--size", a->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--projection", a->projection, "pinhole or orthographic")->capture_default_str();
  cmd->add_option("--noise", a->noise, "Segmentation noise: shadow=S,blocks=S,speckle=S,fragment=S (strengths 0-1)");
  cmd->add_option("--shape", a->shape, "Body shape: average, thin, broad, child")->capture_default_str();
  cmd->add_option("--clothing", a->clothing, "Clothing: tight, loose, skirt")->capture_default_str();
  cmd->add_option("--height", a->height_m, "Subject height, metres")->capture_default_str();
  cmd->add_option("--fps", a->fps, "Output frame rate")->capture_default_str();
  cmd->add_option("--frames", a->frames, "Frames to render (0 = the whole motion)");
  cmd->add_option("--max-frames", a->max_frames, "Cap on the frame count (0 = none)");
  cmd->add_option("--seed", a->seed, "Seed of motion variations and noise")->capture_default_str();
  cmd->add_option("--start-frame", a->start_frame, "Output frames skipped at the motion's start")->capture_default_str();
  cmd->add_option("--yaw", a->yaw_deg, "Turn every view about the subject, degrees (> 0 toward its left)")->capture_default_str();
  cmd->add_option("--pitch", a->pitch_deg, "Tilt every view, degrees (> 0 looks down)")->capture_default_str();
  cmd->add_option("--visibility-margin", a->visibility_margin,
                  "truth.json visibility: an extremity is visible when its tip stands this share of the subject's "
                  "height off the rest of the body (0: the overlap rule)")
      ->capture_default_str();
  cmd->add_flag("--rgb", a->rgb, "Also write RGB frames (textured person over a textured background)");
  cmd->add_flag("--video", a->video, "Also write each view as a video (FFV1 .avi, read back by OpenCV)");
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->add_flag("--quiet,-q", a->quiet, "No progress on stderr");
  cmd->callback([a, runner] { *runner = [a] { return RunSynth(*a); }; });
}

}  // namespace geomocap::cli
