// geomocap synth: render a synthetic sequence (masks, ground truth, optional RGB and video).
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "geomocap/core/progress.h"
#include "geomocap/synth/appearance.h"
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
  double pitch_deg = 0;
  double yaw_deg = 0;
  int frames = 0;
  int max_frames = 0;
  uint64_t seed = 0;
  int start_frame = 0;
  double visibility_margin = synth::kDefaultVisibilityMargin;
  bool rgb = false;
  bool video = false;
  bool quiet = false;
  std::string out;
  // The colour frames (appearance.h); defaults are AppearanceOptions' own.
  std::string wall = "muted";
  std::string floor = "tiles";
  int wall_objects = 0;
  std::string skin = "none";
  std::string sleeves = "short";
  std::string shirt = "auto", trousers = "auto", shoes = "auto", hair = "auto";
  double camouflage = 0;
  double skin_camouflage = -1;
  double shading = synth::AppearanceOptions{}.shading;
  double sensor_noise = synth::AppearanceOptions{}.noise_sigma;
  double drift_amplitude = synth::AppearanceOptions{}.drift_amplitude;
  double drift_rate = 0;
  std::string drift_shape = "ramp";
  std::string gain_range;
  double gradient = 0;
  double cast_shadow = 0;
  double shadow_ratio = synth::CastShadowOptions{}.ratio;
  double shadow_softness = synth::CastShadowOptions{}.softness_px;
  double shake = 0;
  std::string codec = "ffv1";
  int mjpg_quality = synth::SequenceOptions{}.mjpg_quality;
};

// The appearance flags into `o`; errors name the flag.
Status ParseAppearanceFlags(const SynthArgs& a, synth::AppearanceOptions* o) {
  if (!synth::ParseWallPreset(a.wall, &o->wall)) return InvalidArgumentError("--wall: '" + a.wall + "' is not muted, beige, grey or white");
  if (!synth::ParseFloorPreset(a.floor, &o->floor)) return InvalidArgumentError("--floor: '" + a.floor + "' is not tiles, light, wood or grey");
  o->wall_objects = a.wall_objects;
  if (!synth::ParseSkinTone(a.skin, &o->skin)) {
    return InvalidArgumentError("--skin: '" + a.skin + "' is not none, light, medium, tan, brown or dark");
  }
  if (a.sleeves != "short" && a.sleeves != "long") return InvalidArgumentError("--sleeves: '" + a.sleeves + "' is not short or long");
  o->long_sleeves = a.sleeves == "long";
  std::string why;
  if (!synth::ParseGarment(a.shirt, &o->shirt, &why)) return InvalidArgumentError("--shirt: " + why);
  if (!synth::ParseGarment(a.trousers, &o->trousers, &why)) return InvalidArgumentError("--trousers: " + why);
  if (!synth::ParseGarment(a.shoes, &o->shoes, &why)) return InvalidArgumentError("--shoes: " + why);
  o->bald = a.hair == "none";
  if (!o->bald && !synth::ParseGarment(a.hair, &o->hair, &why)) return InvalidArgumentError("--hair: " + why);
  o->camouflage = a.camouflage;
  o->skin_camouflage = a.skin_camouflage;
  o->shading = a.shading;
  o->noise_sigma = a.sensor_noise;
  o->drift_amplitude = a.drift_amplitude;
  o->drift_rate_per_s = a.drift_rate;
  if (!synth::ParseDriftShape(a.drift_shape, &o->drift_shape)) return InvalidArgumentError("--drift-shape: '" + a.drift_shape + "' is not ramp or triangle");
  if (!a.gain_range.empty()) {
    char tail = 0;
    if (std::sscanf(a.gain_range.c_str(), "%lf,%lf%c", &o->gain_min, &o->gain_max, &tail) != 2) {
      return InvalidArgumentError("--gain-range: '" + a.gain_range + "': expected MIN,MAX");
    }
  }
  o->gradient = a.gradient;
  o->shadow.shape.strength = a.cast_shadow;
  o->shadow.ratio = a.shadow_ratio;
  o->shadow.softness_px = a.shadow_softness;
  o->shake_px = a.shake;
  if (!o->IsValid(&why)) return InvalidArgumentError("appearance: " + why);
  return Status::Ok();
}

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
  o.pitch_deg = a.pitch_deg;
  o.yaw_deg = a.yaw_deg;
  o.frame_rate_hz = a.fps;
  o.num_frames = a.frames;
  o.max_frames = a.max_frames;
  o.seed = a.seed;
  o.start_frame = a.start_frame;
  o.visibility_margin = a.visibility_margin;
  o.rgb = a.rgb;
  o.video = a.video;
  if (Status s = ParseAppearanceFlags(a, &o.appearance); !s.ok()) return fail(s);
  if (!synth::ParseVideoFormat(a.codec, &o.codec)) return fail(InvalidArgumentError("--codec: '" + a.codec + "' is not ffv1, mjpg or h264"));
  o.mjpg_quality = a.mjpg_quality;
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
  cmd->add_option("--pitch", a->pitch_deg, "Camera pitch of every view, degrees (> 0 looks down)")->capture_default_str();
  cmd->add_option("--yaw", a->yaw_deg, "Camera yaw of every view about the subject, degrees (front at yaw, side at 90 + yaw)")
      ->capture_default_str();
  cmd->add_option("--frames", a->frames, "Frames to render (0 = the whole motion)");
  cmd->add_option("--max-frames", a->max_frames, "Cap on the frame count (0 = none)");
  cmd->add_option("--seed", a->seed, "Seed of motion variations and noise")->capture_default_str();
  cmd->add_option("--start-frame", a->start_frame, "Output frames skipped at the motion's start")->capture_default_str();
  cmd->add_option("--visibility-margin", a->visibility_margin,
                  "truth.json visibility: an extremity is visible when its tip stands this share of the subject's "
                  "height off the rest of the body (0: the overlap rule)")
      ->capture_default_str();
  CLI::Option* rgb = cmd->add_flag("--rgb", a->rgb, "Also write RGB frames (textured person over a textured background)");
  CLI::Option* video = cmd->add_flag("--video", a->video, "Also write each view as a video (video.avi, or video.mp4 with --codec h264)");
  cmd->add_option("--codec", a->codec, "Video codec: ffv1 (lossless), mjpg (.avi), h264 (.mp4, libx264)")
      ->check(CLI::IsMember({"ffv1", "mjpg", "h264"}))
      ->needs(video)
      ->capture_default_str();
  cmd->add_option("--mjpg-quality", a->mjpg_quality, "JPEG quality of --codec mjpg")
      ->check(CLI::Range(0, 100))
      ->needs(video)
      ->capture_default_str();
  CLI::App* look = cmd;  // the colour frames' options: each needs --rgb (see the loop below)
  look->add_option("--wall", a->wall, "--rgb: wall preset: muted, beige, grey, white")
      ->check(CLI::IsMember({"muted", "beige", "grey", "white"}))
      ->capture_default_str();
  look->add_option("--floor", a->floor, "--rgb: floor preset: tiles, light, wood, grey")
      ->check(CLI::IsMember({"tiles", "light", "wood", "grey"}))
      ->capture_default_str();
  look->add_option("--wall-objects", a->wall_objects, "--rgb: framed pictures, cabinets and doors on the wall (0-12)")
      ->check(CLI::Range(0, 12))
      ->capture_default_str();
  look->add_option("--skin", a->skin, "--rgb: dress the person with bare skin of this tone: none (abstract patterns), light, "
                   "medium, tan, brown, dark")
      ->check(CLI::IsMember({"none", "light", "medium", "tan", "brown", "dark"}))
      ->capture_default_str();
  look->add_option("--sleeves", a->sleeves, "--rgb with --skin: short (bare forearms) or long")
      ->check(CLI::IsMember({"short", "long"}))
      ->capture_default_str();
  look->add_option("--shirt", a->shirt, "--rgb with --skin: COLOUR[:PATTERN[:BACKDROP[:CAMOUFLAGE]]], e.g. beige:plain or "
                   "auto:checks or grey:plain:wall:0.6; patterns plain, stripes, checks, diagonal; backdrop (the camouflage's "
                   "target) wall, floor; camouflage 0-1 (default --camouflage)")
      ->capture_default_str();
  look->add_option("--trousers", a->trousers, "--rgb with --skin: as --shirt (backdrop: floor unless given)")->capture_default_str();
  look->add_option("--shoes", a->shoes, "--rgb with --skin: as --shirt")->capture_default_str();
  look->add_option("--hair", a->hair, "--rgb with --skin: as --shirt, or none (bald)")->capture_default_str();
  look->add_option("--skin-camouflage", a->skin_camouflage, "--rgb with --skin: the skin's own camouflage (default: --camouflage)");
  look->add_option("--shading", a->shading, "--rgb with --skin: how much the limbs' round shading darkens them, 0-1")
      ->capture_default_str();
  look->add_option("--camouflage", a->camouflage, "--rgb with --skin: pull skin and clothes toward the wall or floor colour "
                   "behind them, 0-1 (Lab)")
      ->capture_default_str();
  look->add_option("--sensor-noise", a->sensor_noise, "--rgb: sensor noise, grey levels (sigma)")->capture_default_str();
  look->add_option("--drift-amplitude", a->drift_amplitude, "--rgb: relative amplitude of the slow lighting sinusoid")
      ->capture_default_str();
  look->add_option("--drift-rate", a->drift_rate, "--rgb: lighting gain change per second (0.05 = 5 %/s; < 0 darkens first)")
      ->capture_default_str();
  look->add_option("--drift-shape", a->drift_shape, "--rgb: ramp (stops at the bound) or triangle (between the bounds)")
      ->check(CLI::IsMember({"ramp", "triangle"}))
      ->capture_default_str();
  look->add_option("--gain-range", a->gain_range, "--rgb: bounds of the drift's gain, MIN,MAX (default 0.6,1.4)");
  look->add_option("--gradient", a->gradient, "--rgb: relative lighting gradient across the image, turning slowly (0-0.5)")
      ->capture_default_str();
  look->add_option("--cast-shadow", a->cast_shadow, "--rgb: size of the soft cast shadow under the feet, 0-1 (not in the masks)")
      ->capture_default_str();
  look->add_option("--shadow-ratio", a->shadow_ratio, "--rgb: floor brightness kept at the shadow's core (0-1)")->capture_default_str();
  look->add_option("--shadow-softness", a->shadow_softness, "--rgb: width of the shadow's soft edge, pixels")->capture_default_str();
  look->add_option("--shake", a->shake, "--rgb: camera shake, pixels: each frame's room shifted by up to this much")
      ->capture_default_str();
  for (const char* name : {"--wall", "--floor", "--wall-objects", "--skin", "--sleeves", "--shirt", "--trousers", "--shoes", "--hair",
                           "--camouflage", "--skin-camouflage", "--shading", "--sensor-noise", "--drift-amplitude", "--drift-rate", "--drift-shape", "--gain-range",
                           "--gradient", "--cast-shadow", "--shadow-ratio", "--shadow-softness", "--shake"}) {
    look->get_option(name)->needs(rgb);
  }
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->add_flag("--quiet,-q", a->quiet, "No progress on stderr");
  cmd->callback([a, runner] { *runner = [a] { return RunSynth(*a); }; });
}

}  // namespace geomocap::cli
