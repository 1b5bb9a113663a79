#include "geomocap/pipeline/roundtrip.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomocap/eval/ground_truth.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/pipeline/capture_session.h"
#include "geomocap/pipeline/truth_roles.h"
#include "geomocap/rig/kinematics.h"
#include "geomocap/synth/camera.h"
#include "geomocap/core/percentile.h"

namespace geomocap::pipeline {

using R = rig::BoneRole;

namespace {

namespace fs = std::filesystem;

constexpr R kEffectors[] = {R::kHeadTop, R::kLeftHandTip, R::kRightHandTip, R::kLeftToe, R::kRightToe};
constexpr R kMiddles[] = {R::kLeftElbow, R::kRightElbow, R::kLeftKnee, R::kRightKnee};


Pose3dEvalRow Row(const char* what, const char* unit, const std::vector<double>& v) {
  return {what, unit, static_cast<long>(v.size()), Percentile(v, 0.5), Percentile(v, 0.9)};
}

// Removes the temporary render folder on every way out.
struct TempDir {
  fs::path path;
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

using Toes = std::vector<std::array<Eigen::Vector3d, 2>>;

FootSkating MeasureSkating(const Toes& toes, double contact_height, double skate_distance) {
  FootSkating s;
  long skating = 0;
  double slide = 0;
  for (int side = 0; side < 2; ++side) {
    int begin = -1;
    for (size_t f = 0; f <= toes.size(); ++f) {
      const bool contact = f < toes.size() && toes[f][static_cast<size_t>(side)].y() < contact_height;
      if (contact) {
        ++s.contact_frames;
        if (f > 0) {
          const Eigen::Vector3d d = toes[f][static_cast<size_t>(side)] - toes[f - 1][static_cast<size_t>(side)];
          skating += std::hypot(d.x(), d.z()) > skate_distance ? 1 : 0;
        }
        if (begin < 0) begin = static_cast<int>(f);
      } else if (begin >= 0) {
        if (static_cast<int>(f) - begin >= 2) {
          const Eigen::Vector3d d = toes[f - 1][static_cast<size_t>(side)] - toes[static_cast<size_t>(begin)][static_cast<size_t>(side)];
          slide += std::hypot(d.x(), d.z());
          ++s.contacts;
        }
        begin = -1;
      }
    }
  }
  s.skating_share = s.contact_frames > 0 ? static_cast<double>(skating) / static_cast<double>(s.contact_frames) : 0;
  s.slide_per_contact_cm = s.contacts > 0 ? 100 * slide / s.contacts : 0;
  return s;
}

Toes ClipToes(const rig::Clip& clip, const retarget::Character& c) {
  Toes toes;
  std::vector<Eigen::Isometry3d> w(c.skeleton.joints.size());
  for (const rig::Pose& p : clip.poses) {
    rig::ComputeWorldTransforms(c.skeleton, p, w);
    toes.push_back({retarget::RolePosition(c, w, R::kLeftToe), retarget::RolePosition(c, w, R::kRightToe)});
  }
  return toes;
}

// Replaces each frame's labels by the truth's tips (RoundtripOptions::labels), visible ones or all. A
// tip seen in both views is placed by both (x and height from the front, depth from the side);
// in one view, its other coordinate is the tracker's, or the silhouette's centre plane; seen
// in neither, there is no point (nothing held).
struct TruthRelabel {
  std::array<std::optional<eval::GroundTruth>, 2> views;  // front, side
  bool all = false;                                        // every tip, visible or not
  void operator()(int frame, fusion::TrackedFrame3d* points) const {
    for (int k = 0; k < fusion::kNumLabels; ++k) {
      std::array<std::optional<ImagePoint>, 2> seen;
      std::array<std::optional<Eigen::Vector3d>, 2> world;  // the point each view puts it at (travel included)
      for (int v = 0; v < 2; ++v) {
        const auto& truth = views[static_cast<size_t>(v)];
        const auto& camera = points->cameras[static_cast<size_t>(v)];
        if (!truth || !camera || frame < 0) continue;
        const auto it = std::lower_bound(truth->frames.begin(), truth->frames.end(), frame,
                                         [](const eval::TruthFrame& t, int f) { return t.frame < f; });
        if (it == truth->frames.end() || it->frame != frame || (!all && !it->visible[static_cast<size_t>(k)])) continue;
        const ImagePoint px = it->tips[static_cast<size_t>(k)];
        seen[static_cast<size_t>(v)] = px;
        const double across = (static_cast<double>(px.x) - camera->origin_x) / camera->px_per_height, up = (camera->origin_y - static_cast<double>(px.y)) / camera->px_per_height;
        world[static_cast<size_t>(v)] = v == 0 ? Eigen::Vector3d(across, up, 0) : Eigen::Vector3d(0, up, -across);
      }
      std::optional<fusion::Point3d>& p = points->points[static_cast<size_t>(k)];
      if (!seen[0] && !seen[1]) {
        p.reset();
        continue;
      }
      const Eigen::Vector3d tracked = p ? Eigen::Vector3d(p->position + points->travel) : points->travel;
      fusion::Point3d q;
      q.label = k;
      q.image = seen;
      Eigen::Vector3d at;
      if (seen[0] && seen[1]) {
        q.source = fusion::Source::kBothViews;
        at = Eigen::Vector3d(world[0]->x(), 0.5 * (world[0]->y() + world[1]->y()), world[1]->z());
      } else if (seen[0]) {
        q.source = fusion::Source::kFrontOnly;
        at = Eigen::Vector3d(world[0]->x(), world[0]->y(), tracked.z());
      } else {
        q.source = fusion::Source::kSideOnly;
        at = Eigen::Vector3d(tracked.x(), world[1]->y(), world[1]->z());
      }
      q.position = at - points->travel;
      p = q;
    }
  }
};

// The captured clip (`captured.clip`, and `locked`: the same with foot locking) against the
// truth rendered in `dir`: the rows, the foot skating and the ground measures of `result`.
Status CompareWithTruth(const RoundtripOptions& options, const fs::path& dir, const CaptureResult& captured, const rig::Clip& locked,
                        RoundtripResult* result) {
  const rig::Clip& clip = captured.clip;
  const retarget::Character& character = captured.character;
  const synth::SequenceOptions& render = options.render;
  GEOMOCAP_ASSIGN_OR_RETURN(const eval::GroundTruth truth, eval::ReadTruthJson(dir / "front"));
  std::vector<R> wanted(std::begin(kEffectors), std::end(kEffectors));
  wanted.insert(wanted.end(), std::begin(kMiddles), std::end(kMiddles));
  const size_t compared = wanted.size();
  for (R r : {R::kLeftHip, R::kRightHip, R::kLeftAnkle, R::kRightAnkle}) wanted.push_back(r);
  GEOMOCAP_ASSIGN_OR_RETURN(const std::vector<int> truth_index, TruthRoleIndices(truth, wanted, dir / "front"));
  // The clip starts at the first frame with a person (Capture trims the others).
  const size_t first = static_cast<size_t>(captured.first_frame);
  const size_t n = std::min(static_cast<size_t>(clip.num_frames()), truth.frames.size() - std::min(first, truth.frames.size()));
  std::vector<double> effector_2d, effector_3d, middle_3d, middle_2d, heading;
  std::vector<Eigen::Isometry3d> w(clip.skeleton.joints.size());
  Toes true_toes, our_toes;
  std::vector<double> lowest_sole;
  const double h = render.body.height_m;
  // World to the front camera's axes as the capture sees them: X its image right, Y its image
  // up, Z toward it (synth camera: x right, y down, z forward).
  const Eigen::Matrix3d to_camera =
      Eigen::Vector3d(1, -1, -1).asDiagonal() * synth::ViewRotation({"front", render.yaw_deg, render.pitch_deg}).transpose();
  // Our soles: the ankle and toe at their rest heights above the floor are on it.
  std::vector<Eigen::Isometry3d> rest(clip.skeleton.joints.size());
  rig::ComputeWorldTransforms(clip.skeleton, rig::RestPose(clip.skeleton), rest);
  const double rest_ankle[2] = {retarget::RolePosition(character, rest, R::kLeftAnkle).y(), retarget::RolePosition(character, rest, R::kRightAnkle).y()};
  const double rest_toe[2] = {retarget::RolePosition(character, rest, R::kLeftToe).y(), retarget::RolePosition(character, rest, R::kRightToe).y()};
  auto forward = [](const Eigen::Vector3d& left_hip, const Eigen::Vector3d& right_hip) {
    const Eigen::Vector3d f = (left_hip - right_hip).cross(Eigen::Vector3d::UnitY());
    return std::atan2(f.x(), f.z());
  };
  for (size_t f = 0; f < n; ++f) {
    const eval::TruthFrame& t = truth.frames[first + f];
    if (t.roles_3d.size() != truth.role_names.size()) return DataError("roundtrip: truth.json frames[" + std::to_string(first + f) + "] has no roles_3d");
    auto truth_at = [&](size_t i) {
      const auto& p = t.roles_3d[static_cast<size_t>(truth_index[i])];
      return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    rig::ComputeWorldTransforms(clip.skeleton, clip.poses[f], w);
    std::vector<Eigen::Vector3d> ours, theirs;
    for (size_t i = 0; i < wanted.size(); ++i) {
      ours.push_back(retarget::RolePosition(character, w, wanted[i]));
      theirs.push_back(to_camera * truth_at(i));
    }
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < compared; ++i) offset += ours[i] - theirs[i];
    offset /= static_cast<double>(compared);
    for (size_t i = 0; i < compared; ++i) {
      const Eigen::Vector3d d = ours[i] - offset - theirs[i];
      if (i < std::size(kEffectors)) {
        effector_3d.push_back(100 * d.norm());
        effector_2d.push_back(100 * std::hypot(d.x(), d.y()) / h);
      } else {
        middle_3d.push_back(100 * d.norm());
        middle_2d.push_back(100 * std::hypot(d.x(), d.y()) / h);
      }
    }
    double dh = forward(ours[compared], ours[compared + 1]) - forward(theirs[compared], theirs[compared + 1]);
    dh = std::remainder(dh, 2 * std::numbers::pi);
    heading.push_back(std::abs(dh) * 180 / std::numbers::pi);
    true_toes.push_back({truth_at(3), truth_at(4)});
    our_toes.push_back({ours[3], ours[4]});
    double low = std::numeric_limits<double>::infinity();
    for (int side = 0; side < 2; ++side) {
      low = std::min({low, ours[compared + 2 + static_cast<size_t>(side)].y() - rest_ankle[side], ours[3 + static_cast<size_t>(side)].y() - rest_toe[side]});
    }
    lowest_sole.push_back(low);
  }
  result->frames = static_cast<long>(n);
  result->rows = {Row("end effectors 2D (front image plane)", "% height", effector_2d), Row("end effectors 3D", "cm", effector_3d),
                 Row("elbows and knees 3D", "cm", middle_3d), Row("elbows and knees 2D (front image plane)", "% height", middle_2d),
                 Row("pelvis heading", "deg", heading)};
  result->truth = MeasureSkating(true_toes, options.contact_height_m, options.skate_distance_m);
  result->unlocked = MeasureSkating(ClipToes(clip, character), options.contact_height_m, options.skate_distance_m);
  result->locked = MeasureSkating(ClipToes(locked, character), options.contact_height_m, options.skate_distance_m);
  // The truth's planted feet: low and still. Its floor is where its toes go lowest (a clip's
  // ground need not be at 0: CMU 02_01's planted toes stand 3-8 cm up).
  std::vector<double> lowest_true;
  for (const auto& t : true_toes) lowest_true.push_back(std::min(t[0].y(), t[1].y()));
  const double true_floor = Percentile(lowest_true, 0.05);
  double slide = 0;
  for (int side = 0; side < 2; ++side) {
    int begin = -1;
    for (size_t f = 0; f <= n; ++f) {
      bool planted = false;
      if (f < n) {
        const Eigen::Vector3d& p = true_toes[f][static_cast<size_t>(side)];
        const Eigen::Vector3d d = f > 0 ? Eigen::Vector3d(p - true_toes[f - 1][static_cast<size_t>(side)]) : Eigen::Vector3d::Zero();
        planted = p.y() - true_floor < options.contact_height_m && std::hypot(d.x(), d.z()) <= options.skate_distance_m;
      }
      if (planted && begin < 0) begin = static_cast<int>(f);
      if (!planted && begin >= 0) {
        if (static_cast<int>(f) - begin >= 3) {
          const Eigen::Vector3d d = our_toes[f - 1][static_cast<size_t>(side)] - our_toes[static_cast<size_t>(begin)][static_cast<size_t>(side)];
          slide += std::hypot(d.x(), d.z());
          ++result->true_contacts;
        }
        begin = -1;
      }
    }
  }
  result->slide_true_contact_cm = result->true_contacts > 0 ? 100 * slide / result->true_contacts : 0;
  long on_floor = 0;
  for (size_t f = 0; f < n; ++f) {
    bool planted = false;
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d& p = true_toes[f][static_cast<size_t>(side)];
      const Eigen::Vector3d d = f > 0 ? Eigen::Vector3d(p - true_toes[f - 1][static_cast<size_t>(side)]) : Eigen::Vector3d::Zero();
      planted = planted || (p.y() - true_floor < options.contact_height_m && std::hypot(d.x(), d.z()) <= options.skate_distance_m);
    }
    if (!planted) continue;
    ++result->true_contact_frames;
    on_floor += std::abs(lowest_sole[f]) <= options.floor_tolerance_m ? 1 : 0;
  }
  result->floor_share = result->true_contact_frames > 0 ? static_cast<double>(on_floor) / static_cast<double>(result->true_contact_frames) : 0;
  return Status::Ok();
}

}  // namespace

StatusOr<RoundtripResult> RunRoundtrip(const RoundtripOptions& options, const rig::RigDefinition& rig, const rig::BoneMap& map) {
  synth::SequenceOptions render = options.render;
  render.rgb = true;
  render.video = true;
  if (render.views == synth::ViewSet::kSide) return InvalidArgumentError("roundtrip: the front view is needed (front or both)");
  const bool two_views = render.views == synth::ViewSet::kBoth;
  TempDir temp;
  fs::path dir = options.work_dir;
  if (dir.empty()) {
    temp.path = fs::temp_directory_path() / ("geomocap-roundtrip-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}()));
    dir = temp.path;
  }
  const synth::SequenceProgress keep_going = [&](int, int) { return !(options.cancelled && options.cancelled()); };
  GEOMOCAP_RETURN_IF_ERROR(synth::RenderSequence(render, dir, keep_going).WithContext("roundtrip: rendering: "));

  // The capture as `geomocap capture` runs it, on the rendered video against the rendered
  // plates; the foot lock measured both ways on the same solved clip.
  std::unique_ptr<media::FrameSource> sources[2];
  CaptureJob job;
  const char* views[2] = {"front", "side"};
  for (int v = 0; v < (two_views ? 2 : 1); ++v) {
    media::FrameSourceOptions so;
    so.prefetch = 2;
    CaptureView& view = v == 0 ? job.front : job.side;
    view.name = (dir / views[v] / "video.avi").string();
    GEOMOCAP_ASSIGN_OR_RETURN(sources[v], media::FrameSource::Open(view.name, so));
    view.source = sources[v].get();
    view.plate_name = (dir / views[v] / "background.png").string();
    view.plate = cv::imread(view.plate_name, cv::IMREAD_COLOR);
    if (view.plate.empty()) return DataError("roundtrip: '" + view.plate_name + "' is not readable");
  }
  job.rig = &rig;
  job.map = &map;
  job.options = options.capture;
  job.options.pose.height_m = render.body.height_m;
  job.cleanup = options.cleanup;
  job.cleanup.foot_lock = FootLockMode::kNever;
  job.fps = render.frame_rate_hz;
  job.keep_solved_clip = true;
  job.cancelled = options.cancelled;
  if (options.labels != RoundtripOptions::Labels::kTracked) {
    auto relabel = std::make_shared<TruthRelabel>();
    relabel->all = options.labels == RoundtripOptions::Labels::kTruthAll;
    for (int v = 0; v < (two_views ? 2 : 1); ++v) {
      GEOMOCAP_ASSIGN_OR_RETURN(relabel->views[static_cast<size_t>(v)], eval::ReadTruthJson(dir / views[v]));
    }
    job.options.pose.relabel = [relabel](int frame, fusion::TrackedFrame3d* points) { (*relabel)(frame, points); };
  }
  const auto start = std::chrono::steady_clock::now();
  CaptureResult captured;
  GEOMOCAP_RETURN_IF_ERROR(Capture(job, nullptr, &captured).WithContext("roundtrip: capture: "));
  rig::Clip& clip = captured.clip;
  const retarget::Character& character = captured.character;
  rig::Clip locked = std::move(captured.solved_clip);
  CleanupOptions cleanup = job.cleanup;
  CleanupReport report;
  cleanup.foot_lock = FootLockMode::kAlways;
  GEOMOCAP_RETURN_IF_ERROR(CleanUpClip(character, captured.limits, cleanup, &locked, &report));
  RoundtripResult result;
  result.two_views = two_views;
  result.frames_lost = captured.summary.lost_frames();
  result.frames_inferred = captured.summary.inferred_frames();
  result.warnings = captured.summary.warnings;
  result.capture_fps = static_cast<double>(captured.summary.frames.size()) /
                       std::max(1e-9, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());

  GEOMOCAP_RETURN_IF_ERROR(CompareWithTruth(options, dir, captured, locked, &result));
  result.silhouette_iou_median = captured.summary.median_silhouette_iou(0);
  result.label_distance_median = captured.summary.median_label_distance();
  result.clip = std::move(clip);
  return result;
}

std::string FormatRoundtripMarkdown(const RoundtripResult& r, const std::string& title) {
  char line[256];
  std::string out = "## " + title + "\n\n";
  std::snprintf(line, sizeof line, "%ld frames, %s; capture %.0f frames/s; silhouette lost in %ld frames, an extremity inferred in %ld\n\n",
                r.frames, r.two_views ? "two views" : "one view", r.capture_fps, r.frames_lost, r.frames_inferred);
  out += line;
  out += "| measure | unit | median | p90 | samples |\n| --- | --- | --- | --- | --- |\n";
  for (const Pose3dEvalRow& row : r.rows) {
    std::snprintf(line, sizeof line, "| %s | %s | %.1f | %.1f | %ld |\n", row.what.c_str(), row.unit.c_str(), row.median, row.p90, row.samples);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "\nGround: the lowest sole within 2 cm of the floor in %.0f %% of %ld true contact frames; the toe slides %.1f cm over each of %d true contacts.\n"
                "Fit against the images: silhouette IoU median %.2f, labels %.1f %% of the height from the body.\n",
                100 * r.floor_share, r.true_contact_frames, r.slide_true_contact_cm, r.true_contacts, r.silhouette_iou_median,
                100 * r.label_distance_median);
  out += line;
  out += "\n| foot skating | contact frames | skating share | contacts | slide per contact (cm) |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& [name, s] : {std::pair{"true motion", &r.truth}, {"captured, no foot lock", &r.unlocked}, {"captured, foot lock", &r.locked}}) {
    std::snprintf(line, sizeof line, "| %s | %ld | %.2f | %d | %.1f |\n", name, s->contact_frames, s->skating_share, s->contacts, s->slide_per_contact_cm);
    out += line;
  }
  return out;
}

std::string FormatRoundtripJson(const RoundtripResult& r, const std::string& title) {
  nlohmann::ordered_json j;
  j["title"] = title;
  j["frames"] = r.frames;
  j["views"] = r.two_views ? 2 : 1;
  j["capture_fps"] = r.capture_fps;
  j["frames_lost"] = r.frames_lost;
  j["frames_inferred"] = r.frames_inferred;
  for (const Pose3dEvalRow& row : r.rows) j["rows"].push_back({{"what", row.what}, {"unit", row.unit}, {"median", row.median}, {"p90", row.p90}, {"samples", row.samples}});
  j["ground"] = {{"true_contact_frames", r.true_contact_frames},
                 {"floor_share", r.floor_share},
                 {"true_contacts", r.true_contacts},
                 {"slide_true_contact_cm", r.slide_true_contact_cm}};
  j["silhouette_iou_median"] = r.silhouette_iou_median;
  j["label_distance_median_pct"] = r.label_distance_median < 0 ? -1.0 : 100 * r.label_distance_median;
  for (const auto& [name, s] : {std::pair{"truth", &r.truth}, {"unlocked", &r.unlocked}, {"locked", &r.locked}}) {
    j["foot_skating"][name] = {{"contact_frames", s->contact_frames},
                               {"skating_share", s->skating_share},
                               {"contacts", s->contacts},
                               {"slide_per_contact_cm", s->slide_per_contact_cm}};
  }
  return j.dump(1) + "\n";
}

}  // namespace geomocap::pipeline
