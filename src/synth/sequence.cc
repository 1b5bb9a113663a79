#include "geomocap/synth/sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "geomocap/core/atomic_file.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/media/video.h"
#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/synth/contact_sheet.h"
#include "geomocap/synth/part_image.h"
#include "geomocap/synth/render.h"

#ifndef GEOMOCAP_DEFAULT_RIGS_DIR
#define GEOMOCAP_DEFAULT_RIGS_DIR "rigs"
#endif

namespace geomocap::synth {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

double Round(double v, double unit) { return std::round(v / unit) * unit; }

json Point2(const Eigen::Vector2d& p) { return json::array({Round(p.x(), 0.01), Round(p.y(), 0.01)}); }
json Point3(const Eigen::Vector3d& p) {
  return json::array({Round(p.x(), 1e-4), Round(p.y(), 1e-4), Round(p.z(), 1e-4)});
}

// The colour frames' cast shadow when only the mask noise asks for one: the noise's own pixels
// (no soft edge, nothing behind the feet), keeping the floor's colour at this share of its
// brightness.
constexpr double kNoiseShadowRatio = 0.6;

std::string Numbered(const char* stem, int frame) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%05d.png", stem, frame);
  return buf;
}

// The vitruvian rig's own bone map: its joints are named after the roles.
rig::BoneMap VitruvianMap() {
  rig::BoneMap map;
  map.name = "vitruvian";
  for (int r = 0; r < rig::kNumBoneRoles; ++r)
    map.roles[static_cast<size_t>(r)] = {{rig::BoneRoleName(static_cast<rig::BoneRole>(r)), false}};
  return map;
}

Status MakeDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError(dir.string() + ": cannot create directory: " + ec.message());
  return Status::Ok();
}

// The header keys one per line, then one frame per line: diffable and greppable by frame.
std::string TruthText(const json& header, const json& frames) {
  std::string text = "{\n";
  for (const auto& [key, value] : header.items()) text += "  \"" + key + "\": " + value.dump() + ",\n";
  text += "  \"frames\": [\n";
  for (size_t k = 0; k < frames.size(); ++k) text += "    " + frames[k].dump() + (k + 1 < frames.size() ? ",\n" : "\n");
  text += "  ]\n}\n";
  return text;
}

json GarmentJson(const Garment& g) {
  return {{"colour", g.auto_colour ? std::string("auto") : ColourText(g.bgr)},
          {"pattern", PatternName(g.pattern)},
          {"camouflage_toward", BackdropName(g.camouflage_toward)},
          {"camouflage", g.camouflage >= 0 ? json(g.camouflage) : json(nullptr)}};
}

// Every appearance option as rendered (the manifest's "appearance" keys, bench/segmentation_hard/README.md).
json AppearanceJson(const AppearanceOptions& a) {
  json j;
  j["wall"] = WallPresetName(a.wall);
  j["floor"] = FloorPresetName(a.floor);
  j["wall_objects"] = a.wall_objects;
  j["skin"] = SkinToneName(a.skin);
  j["sleeves"] = a.long_sleeves ? "long" : "short";
  j["shirt"] = GarmentJson(a.shirt);
  j["trousers"] = GarmentJson(a.trousers);
  j["shoes"] = GarmentJson(a.shoes);
  j["hair"] = a.bald ? json("none") : GarmentJson(a.hair);
  j["camouflage"] = a.camouflage;
  j["skin_camouflage"] = a.skin_camouflage >= 0 ? json(a.skin_camouflage) : json(nullptr);
  j["shading"] = a.shading;
  j["pattern_period_px"] = a.pattern_period_px;
  j["sensor_noise"] = a.noise_sigma;
  j["drift"] = {{"amplitude", a.drift_amplitude},   {"period_frames", a.drift_period_frames},
                {"rate_per_s", a.drift_rate_per_s}, {"shape", DriftShapeName(a.drift_shape)},
                {"gain_min", a.gain_min},           {"gain_max", a.gain_max},
                {"gradient", a.gradient},           {"gradient_turn_deg_per_s", a.gradient_turn_deg_per_s}};
  j["shadow"] = {{"strength", a.shadow.shape.strength}, {"ratio", a.shadow.ratio},
                 {"softness_px", a.shadow.softness_px}, {"behind", a.shadow.behind},
                 {"reach_px", a.shadow.shape.reach_px},  {"depth_px", a.shadow.shape.depth_px},
                 {"light_side", a.shadow.shape.light_side}};
  j["shake_px"] = a.shake_px;
  return j;
}

struct ViewState {
  ViewRig rig;
  fs::path dir;
  json frames = json::array();
  std::optional<AppearanceRenderer> appearance;
  std::unique_ptr<media::VideoWriter> video;
};

// Where the subject's lower foot meets the floor (world y = 0), in image rows: the line the
// cast shadow lies on.
double FloorRow(const SubjectFrame& subject, const Camera& cam) {
  const Eigen::Vector3d& l = subject.roles[static_cast<size_t>(rig::BoneRole::kLeftToe)];
  const Eigen::Vector3d& r = subject.roles[static_cast<size_t>(rig::BoneRole::kRightToe)];
  Eigen::Vector3d ground = l.y() < r.y() ? l : r;
  ground.y() = 0;
  Eigen::Vector2d px;
  return cam.Project(ground, &px) ? px.y() : -1;
}

}  // namespace

const char* ViewSetName(ViewSet views) {
  switch (views) {
    case ViewSet::kFront: return "front";
    case ViewSet::kSide: return "side";
    case ViewSet::kBoth: return "both";
  }
  return "front";
}

bool ParseViewSet(const std::string& name, ViewSet* views) {
  for (ViewSet v : {ViewSet::kFront, ViewSet::kSide, ViewSet::kBoth}) {
    if (name == ViewSetName(v)) {
      *views = v;
      return true;
    }
  }
  return false;
}

const char* VideoFormatName(VideoFormat format) {
  switch (format) {
    case VideoFormat::kFfv1: return "ffv1";
    case VideoFormat::kMjpg: return "mjpg";
    case VideoFormat::kH264: return "h264";
  }
  return "ffv1";
}

bool ParseVideoFormat(const std::string& name, VideoFormat* format) {
  for (VideoFormat f : {VideoFormat::kFfv1, VideoFormat::kMjpg, VideoFormat::kH264}) {
    if (name == VideoFormatName(f)) {
      *format = f;
      return true;
    }
  }
  return false;
}

const char* VideoFileName(VideoFormat format) { return format == VideoFormat::kH264 ? "video.mp4" : "video.avi"; }

Status SequenceOptions::Validate() const {
  if (!(frame_rate_hz > 0 && frame_rate_hz <= 1000)) return InvalidArgumentError("frame_rate_hz must be in (0, 1000]");
  if (num_frames < 0 || num_frames > 1000000) return InvalidArgumentError("num_frames must be in [0, 1000000]");
  if (max_frames < 0) return InvalidArgumentError("max_frames must be >= 0");
  if (bvh_path.empty()) {
    bool known = false;
    for (const std::string& n : ProceduralMotionNames()) known |= n == motion;
    if (!known) return InvalidArgumentError("motion '" + motion + "': unknown (dodge, ballet, wave, jumping_jacks, walk, wheelchair)");
  } else if (bone_map_path.empty()) {
    return InvalidArgumentError("bone_map_path: required with bvh_path (" + bvh_path.string() + "); see rigs/maps/");
  }
  if (!std::isfinite(pitch_deg) || std::abs(pitch_deg) >= 89) return InvalidArgumentError("pitch_deg must be in (-89, 89)");
  if (!std::isfinite(yaw_deg) || std::abs(yaw_deg) > 180) return InvalidArgumentError("yaw_deg must be in [-180, 180]");
  if (start_frame < 0 || start_frame > 1000000) return InvalidArgumentError("start_frame must be in [0, 1000000]");
  if (!(visibility_margin >= 0 && visibility_margin <= 0.5)) {
    return InvalidArgumentError("visibility_margin must be in [0, 0.5] (a share of the subject's height)");
  }
  std::string why;
  if (!noise.IsValid(&why)) return InvalidArgumentError("noise: " + why);
  if (rgb && !appearance.IsValid(&why)) return InvalidArgumentError("appearance: " + why);
  if (codec != VideoFormat::kFfv1 && !video) {
    return InvalidArgumentError(std::string("codec: '") + VideoFormatName(codec) + "' needs the video output (video)");
  }
  if (mjpg_quality < 0 || mjpg_quality > 100) return InvalidArgumentError("mjpg_quality must be in [0, 100]");
  GEOMOCAP_RETURN_IF_ERROR(body.Validate());
  return camera.Validate();
}

Status RenderSequence(const SequenceOptions& options, const fs::path& out, const SequenceProgress& progress) {
  GEOMOCAP_RETURN_IF_ERROR(options.Validate());

  // The motion, as a subject in the world frame.
  rig::Clip clip;
  rig::BoneMap map;
  Facing facing = options.facing;
  std::vector<std::string> warnings;
  CameraOptions camera = options.camera;
  if (options.bvh_path.empty()) {
    const fs::path rig_path =
        options.rig_path.empty() ? fs::path(GEOMOCAP_DEFAULT_RIGS_DIR) / "vitruvian.json" : options.rig_path;
    GEOMOCAP_ASSIGN_OR_RETURN(const rig::RigDefinition rig, rig::LoadRigJson(rig_path));
    MotionOptions mo;
    mo.frame_rate_hz = options.frame_rate_hz;
    mo.num_frames = options.num_frames;
    mo.seed = options.seed;
    if (options.max_frames > 0 && (mo.num_frames == 0 || mo.num_frames > options.max_frames)) {
      const int natural = mo.num_frames > 0 ? mo.num_frames : DefaultFrames(options.motion, mo.frame_rate_hz);
      mo.num_frames = std::min(natural, options.max_frames);
    }
    if (options.start_frame > 0) {
      if (mo.num_frames == 0) mo.num_frames = DefaultFrames(options.motion, mo.frame_rate_hz) - options.start_frame;
      if (mo.num_frames < 1) {
        return InvalidArgumentError("start_frame " + std::to_string(options.start_frame) + ": past the end of '" +
                                    options.motion + "' (" + std::to_string(DefaultFrames(options.motion, mo.frame_rate_hz)) +
                                    " frames)");
      }
      mo.num_frames += options.start_frame;
    }
    GEOMOCAP_ASSIGN_OR_RETURN(clip, MakeProceduralMotion(options.motion, rig, mo));
    map = VitruvianMap();
    facing = Facing::kFileAxes;  // authored in the world frame (walk crosses the frame sideways)
    if (options.motion_camera_schedule)
      DefaultDistanceSchedule(options.motion, &camera.distance_factor_start, &camera.distance_factor_end);
  } else {
    GEOMOCAP_ASSIGN_OR_RETURN(rig::BvhClip bvh, rig::ReadBvh(options.bvh_path));
    clip = std::move(bvh.clip);
    warnings = std::move(bvh.warnings);
    GEOMOCAP_ASSIGN_OR_RETURN(map, rig::LoadBoneMapJson(options.bone_map_path));
  }
  PrepareOptions po;
  po.height_m = options.body.height_m;
  po.facing = facing;
  po.limb_length_factor = LimbLengthFactor(options.body.shape);
  const std::string source = options.bvh_path.empty() ? options.motion : options.bvh_path.string();
  auto prepared_or = PrepareMotion(std::move(clip), map, po);
  if (!prepared_or.ok()) return prepared_or.status().WithContext(source + ": ");
  const PreparedMotion& motion = *prepared_or;

  const int start = options.start_frame;
  int n = options.num_frames > 0
              ? options.num_frames
              : static_cast<int>(std::floor(motion.clip.duration_s() * options.frame_rate_hz + 1e-9)) + 1 - start;
  if (options.max_frames > 0) n = std::min(n, options.max_frames);
  if (!options.bvh_path.empty() && options.num_frames == 0 && motion.clip.num_frames() < 2) n = 1 - start;
  if (n < 1) {
    return InvalidArgumentError(source + ": start_frame " + std::to_string(start) + " is past the clip's end (" +
                                std::to_string(n + start) + " frames at " + std::to_string(options.frame_rate_hz) + " Hz)");
  }

  // Every frame's subject and body first: auto-framing sees the whole motion.
  std::vector<SubjectFrame> subjects(static_cast<size_t>(n));
  std::vector<std::vector<Primitive>> bodies(static_cast<size_t>(n));
  SubjectContext sctx;
  for (int k = 0; k < n; ++k) {
    SubjectAt(motion, (k + start) / options.frame_rate_hz, &sctx, &subjects[static_cast<size_t>(k)]);
    BuildBody(subjects[static_cast<size_t>(k)].roles, options.body, &bodies[static_cast<size_t>(k)]);
  }

  std::vector<ViewOptions> view_list;
  if (options.views != ViewSet::kSide) view_list.push_back({"front", options.yaw_deg, options.pitch_deg});
  if (options.views != ViewSet::kFront) view_list.push_back({"side", 90 + options.yaw_deg, options.pitch_deg});
  std::vector<ViewState> views;
  AppearanceOptions appearance = options.appearance;
  appearance.frame_rate_hz = options.frame_rate_hz;
  if (options.noise.shadow.strength > 0 && appearance.shadow.shape.strength == 0) {
    appearance.shadow.shape = options.noise.shadow;
    appearance.shadow.ratio = kNoiseShadowRatio;
    appearance.shadow.softness_px = 0;
    appearance.shadow.behind = 0;
  }
  const bool dressed = appearance.skin != SkinTone::kNone;
  for (const ViewOptions& v : view_list) {
    ViewState s;
    s.rig = FrameView(camera, v, options.body.height_m, bodies);
    s.dir = out / v.name;
    GEOMOCAP_RETURN_IF_ERROR(MakeDir(s.dir / "masks"));
    GEOMOCAP_RETURN_IF_ERROR(MakeDir(s.dir / "regions"));
    if (!options.noise.IsIdentity()) GEOMOCAP_RETURN_IF_ERROR(MakeDir(s.dir / "clean"));
    if (options.rgb) {
      GEOMOCAP_RETURN_IF_ERROR(MakeDir(s.dir / "frames"));
      GEOMOCAP_ASSIGN_OR_RETURN(AppearanceRenderer a,
                                AppearanceRenderer::Create(camera.image_size, appearance, options.seed * 2 + views.size()));
      // The empty room as the first frame lights it: the plate a user films before stepping in.
      cv::Mat plate;
      a.RenderPlate(0, &plate);
      GEOMOCAP_RETURN_IF_ERROR(media::WriteImageAtomically(s.dir / "background.png", plate));
      s.appearance.emplace(std::move(a));
    }
    if (options.video) {
      s.video = std::make_unique<media::VideoWriter>();
      media::VideoWriterOptions vo;
      vo.fps = options.frame_rate_hz;
      switch (options.codec) {
        case VideoFormat::kFfv1: vo.codec = media::VideoCodec::kFfv1; break;
        case VideoFormat::kMjpg:
          vo.codec = media::VideoCodec::kMjpeg;
          vo.quality = options.mjpg_quality;
          break;
        case VideoFormat::kH264: vo.codec = media::VideoCodec::kH264; break;
      }
      GEOMOCAP_RETURN_IF_ERROR(s.video->Open(s.dir / VideoFileName(options.codec), camera.image_size, vo));
    }
    views.push_back(std::move(s));
  }
  const bool noisy = !options.noise.IsIdentity();
  cv::Mat segmented, fragment, bgr, parts, shade;

  std::vector<Primitive2D> projected;
  cv::Mat mask, regions;
  TruthContext tctx;
  FrameTruth truth;
  const int total = n * static_cast<int>(views.size());
  int done = 0;
  // preview.png: eight key frames of the first view, tips marked in their label colours.
  const std::vector<int> key_frames = KeyFrames(n, 8);
  std::vector<ContactSheetFrame> sheet;
  for (int k = 0; k < n; ++k) {
    const SubjectFrame& subject = subjects[static_cast<size_t>(k)];
    for (ViewState& view : views) {
      const Camera cam = CameraAt(view.rig, k, n);
      ProjectBody(bodies[static_cast<size_t>(k)], cam, &projected);
      RasteriseMask(projected, cam.image_size, 0, &mask);
      // The margin scales with the subject as the camera sees it: the standing height
      // projected at the hips' depth (constant under orthographic cameras).
      const double body_height_px = cam.ProjectLength(
          options.body.height_m, cam.ToCamera(subject.roles[static_cast<size_t>(rig::BoneRole::kHips)]).z());
      ComputeRegionsAndVisibility(projected, mask, options.visibility_margin * body_height_px, &tctx, &regions, &truth);
      if (&view == &views.front() && std::find(key_frames.begin(), key_frames.end(), k) != key_frames.end()) {
        ContactSheetFrame f{mask.clone(), k, {}};
        for (int l = 0; l < kNumLabels; ++l) {
          const Eigen::Vector2d& t = truth.tips[static_cast<size_t>(l)];
          f.marks.push_back({cv::Point2d(t.x(), t.y()), LabelColour(l)});
        }
        sheet.push_back(std::move(f));
      }
      const cv::Mat* written = &mask;
      if (noisy) {
        const size_t v = static_cast<size_t>(&view - views.data());
        const cv::Point2d feet[2] = {{truth.tips[3].x(), truth.tips[3].y()}, {truth.tips[4].x(), truth.tips[4].y()}};
        NoiseScene scene{feet, FloorRow(subject, cam), nullptr};
        if (options.noise.fragment.strength > 0) {
          // The missing fragment takes turns between the hands, a second at a time.
          const uint8_t bit = (k / std::max(1, static_cast<int>(options.frame_rate_hz))) % 2 == 0 ? 2 : 4;
          cv::bitwise_and(regions, cv::Scalar(bit), fragment);
          scene.fragment_region = &fragment;
        }
        GEOMOCAP_RETURN_IF_ERROR(ApplyNoise(mask, scene, options.noise, options.seed * 31 + v, k, &segmented));
        GEOMOCAP_RETURN_IF_ERROR(media::WriteImageAtomically(view.dir / "clean" / Numbered("mask", k), mask));
        written = &segmented;
      }
      GEOMOCAP_RETURN_IF_ERROR(media::WriteImageAtomically(view.dir / "masks" / Numbered("mask", k), *written));
      if (view.appearance) {
        // The cast shadow lies where the mask noise's would, with the same jitter (its seed).
        const size_t v = static_cast<size_t>(&view - views.data());
        const cv::Point2d feet[2] = {{truth.tips[3].x(), truth.tips[3].y()}, {truth.tips[4].x(), truth.tips[4].y()}};
        const AppearanceScene scene{feet, FloorRow(subject, cam), NoiseSeed(options.seed * 31 + v, k, 0), dressed ? &shade : nullptr};
        if (dressed) RasteriseParts(bodies[static_cast<size_t>(k)], projected, cam, &parts, &shade);
        GEOMOCAP_RETURN_IF_ERROR(view.appearance->Render(mask, dressed ? &parts : nullptr, scene, k, &bgr));
        GEOMOCAP_RETURN_IF_ERROR(media::WriteImageAtomically(view.dir / "frames" / Numbered("frame", k), bgr));
      }
      if (view.video) GEOMOCAP_RETURN_IF_ERROR(view.video->Write(view.appearance ? bgr : *written));
      GEOMOCAP_RETURN_IF_ERROR(media::WriteImageAtomically(view.dir / "regions" / Numbered("regions", k), regions));
      json f;
      f["frame"] = k;
      f["silhouette_area"] = truth.silhouette_area;
      json tips = json::object(), visible = json::object(), overlap = json::object(), clearance = json::object();
      for (int l = 0; l < kNumLabels; ++l) {
        const size_t lu = static_cast<size_t>(l);
        tips[LabelName(static_cast<Label>(l))] = Point2(truth.tips[lu]);
        visible[LabelName(static_cast<Label>(l))] = truth.visible[lu];
        overlap[LabelName(static_cast<Label>(l))] = truth.visible_overlap[lu];
        clearance[LabelName(static_cast<Label>(l))] = Round(truth.clearance_px[lu], 0.01);
      }
      f["tips"] = std::move(tips);
      f["visible"] = std::move(visible);
      f["visible_overlap"] = std::move(overlap);
      f["clearance_px"] = std::move(clearance);
      f["body_height_px"] = Round(body_height_px, 0.01);
      json j2 = json::array(), j3 = json::array();
      for (const Eigen::Vector3d& p : subject.joints) {
        Eigen::Vector2d px;
        cam.Project(p, &px);
        j2.push_back(Point2(px));
        j3.push_back(Point3(p));
      }
      json r3 = json::array();
      for (const Eigen::Vector3d& p : subject.roles) r3.push_back(Point3(p));
      f["joints_2d"] = std::move(j2);
      f["joints_3d"] = std::move(j3);
      f["roles_3d"] = std::move(r3);
      view.frames.push_back(std::move(f));
      ++done;
      if (progress && !progress(done, total))
        return CancelledError("synth: interrupted at frame " + std::to_string(k) + " of " + out.string());
    }
  }

  json joint_names = json::array();
  for (const rig::Joint& j : motion.clip.skeleton.joints) joint_names.push_back(j.name);
  json role_names = json::array();
  for (int r = 0; r < rig::kNumBoneRoles; ++r) role_names.push_back(rig::BoneRoleName(static_cast<rig::BoneRole>(r)));
  json labels = json::array();
  for (int l = 0; l < kNumLabels; ++l) labels.push_back(LabelName(static_cast<Label>(l)));
  json cameras = json::array();
  for (ViewState& view : views) {
    json t;
    t["version"] = 2;
    t["view"] = view.rig.view.name;
    t["visibility"] = {{"rule", "protrusion"}, {"margin", options.visibility_margin}};
    t["image_size"] = {camera.image_size.width, camera.image_size.height};
    t["frame_rate_hz"] = options.frame_rate_hz;
    t["labels"] = labels;
    t["joint_names"] = joint_names;
    t["role_names"] = role_names;
    GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(view.dir / "truth.json", TruthText(t, view.frames)));
    const Camera first = CameraAt(view.rig, 0, n), last = CameraAt(view.rig, n - 1, n);
    json c;
    c["view"] = view.rig.view.name;
    c["yaw_deg"] = view.rig.view.yaw_deg;
    c["pitch_deg"] = view.rig.view.pitch_deg;
    c["projection"] = ProjectionName(camera.projection);
    c["focal_px_first"] = first.focal_px;
    c["focal_px_last"] = last.focal_px;
    c["position_m_first"] = Point3(first.position);
    c["position_m_last"] = Point3(last.position);
    c["target_m"] = Point3(view.rig.target);
    c["fov_y_deg"] = camera.fov_y_deg;
    c["fill"] = camera.fill;
    c["distance_factor_start"] = camera.distance_factor_start;
    c["distance_factor_end"] = camera.distance_factor_end;
    cameras.push_back(std::move(c));
  }
  for (ViewState& view : views) {
    if (view.video) GEOMOCAP_RETURN_IF_ERROR(view.video->Close());
  }
  GEOMOCAP_ASSIGN_OR_RETURN(const cv::Mat preview, MakeContactSheet(sheet, {}));
  GEOMOCAP_RETURN_IF_ERROR(media::WriteImageAtomically(out / "preview.png", preview));

  json seq;
  seq["version"] = 1;
  seq["generator"] = "geomocap synth";
  seq["motion"] = options.bvh_path.empty() ? json(options.motion) : json(nullptr);
  seq["bvh_path"] = options.bvh_path.empty() ? json(nullptr) : json(options.bvh_path.string());
  seq["bone_map"] = map.name;
  seq["skeleton_joints"] = motion.clip.skeleton.num_joints();
  seq["measured_height_file_units"] = motion.measured_height;
  seq["height_m"] = options.body.height_m;
  seq["body"] = {{"shape", BodyShapeName(options.body.shape)},
                 {"clothing", ClothingName(options.body.clothing)},
                 {"radius_scale", options.body.radius_scale}};
  seq["facing"] = facing == Facing::kFrontCamera ? "front_camera" : "file_axes";
  seq["cameras"] = std::move(cameras);
  seq["image_size"] = {camera.image_size.width, camera.image_size.height};
  seq["frame_rate_hz"] = options.frame_rate_hz;
  seq["num_frames"] = n;
  seq["seed"] = options.seed;
  seq["start_frame"] = options.start_frame;
  seq["visibility_margin"] = options.visibility_margin;
  seq["noise"] = noisy ? json{{"shadow", options.noise.shadow.strength},
                               {"blocks", options.noise.blocks.strength},
                               {"speckle", options.noise.speckle.strength},
                               {"fragment", options.noise.fragment.strength}}
                        : json(nullptr);
  seq["rgb"] = options.rgb;
  seq["appearance"] = options.rgb ? AppearanceJson(appearance) : json(nullptr);
  seq["video"] = options.video;
  seq["video_file"] = options.video ? json(VideoFileName(options.codec)) : json(nullptr);
  seq["codec"] = options.video ? json(VideoFormatName(options.codec)) : json(nullptr);
  seq["mjpg_quality"] = options.video && options.codec == VideoFormat::kMjpg ? json(options.mjpg_quality) : json(nullptr);
  seq["views"] = json::array();
  for (const ViewState& v : views) seq["views"].push_back(v.rig.view.name);
  seq["warnings"] = warnings;
  return WriteFileAtomically(out / "sequence.json", seq.dump(2) + "\n");
}

}  // namespace geomocap::synth
