// Rendering a whole synthetic sequence to a folder, with the exact ground truth of
// docs/GROUND_TRUTH.md: the entry point behind `geomocap synth`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "geomocap/core/status.h"
#include "geomocap/synth/body.h"
#include "geomocap/synth/camera.h"
#include "geomocap/synth/motions.h"
#include "geomocap/synth/appearance.h"
#include "geomocap/synth/noise.h"

namespace geomocap::synth {

enum class ViewSet { kFront, kSide, kBoth };
const char* ViewSetName(ViewSet views);  // "front", "side", "both"
bool ParseViewSet(const std::string& name, ViewSet* views);

// The default visibility margin, share of the standing height: measured on the benchmark
// suites (docs/GROUND_TRUTH.md, "Choosing the margin").
inline constexpr double kDefaultVisibilityMargin = 0.03;
// How <view>/video.* is encoded. What Debian 12's OpenCV 4.6 + FFmpeg 5.1 writes and reads back
// was checked (media/video.h): FFV1 is bit-exact; MJPG and H.264 (libx264, yuv420p) are the lossy
// codecs of webcams and phones, whose block artefacts and chroma subsampling a segmenter meets
// in real footage.
enum class VideoFormat {
  kFfv1,  // video.avi, lossless
  kMjpg,  // video.avi, Motion JPEG at SequenceOptions::mjpg_quality
  kH264,  // video.mp4, H.264 (FFmpeg's libx264 defaults: CRF 23)
};
const char* VideoFormatName(VideoFormat format);  // "ffv1", "mjpg", "h264"
bool ParseVideoFormat(const std::string& name, VideoFormat* format);
const char* VideoFileName(VideoFormat format);    // "video.avi", "video.mp4"

struct SequenceOptions {
  // What moves. A procedural motion (ProceduralMotionNames()) on the vitruvian rig, unless
  // `bvh_path` is set: then that clip, whose roles `bone_map_path` names (rigs/maps/*.json).
  std::string motion = "dodge";
  std::filesystem::path bvh_path;
  std::filesystem::path bone_map_path;
  // The rig of procedural motions; empty = rigs/vitruvian.json of the source tree this library
  // was built from (GEOMOCAP_DEFAULT_RIGS_DIR). An installed CLI should pass its data dir.
  std::filesystem::path rig_path;

  // Timing. Output frames are sampled at `frame_rate_hz` (BVH clips are resampled: CMU is
  // 120 Hz); `num_frames` = 0 renders the whole clip (procedural: DefaultFrames), and
  // `max_frames` > 0 caps the count after that.
  double frame_rate_hz = 30;
  int num_frames = 0;
  int max_frames = 0;
  // Output frames skipped at the motion's start: frame k shows the motion at (k + start_frame)
  // / frame_rate_hz; `num_frames` = 0 then renders from there to the end.
  int start_frame = 0;
  // Seeds the procedural motions' variations (MotionOptions::seed); recorded in sequence.json.
  uint64_t seed = 0;

  // Who moves: body shape, clothing, height (metres).
  BodyOptions body;
  Facing facing = Facing::kFrontCamera;

  // How it is seen. `camera` sets the projection, image size, fill and distance schedule for
  // every view; `views` picks front (yaw 0), side (yaw +90, camera on the subject's left) or
  // both; `pitch_deg` tilts every view (> 0 looks down); `yaw_deg` turns every view about
  // the subject (> 0 toward the subject's left: front at yaw_deg, side at 90 + yaw_deg).
  ViewSet views = ViewSet::kFront;
  CameraOptions camera;
  double pitch_deg = 0;
  double yaw_deg = 0;
  // true: the motion's own distance schedule (DefaultDistanceSchedule: ballet comes closer)
  // replaces camera.distance_factor_start/end for procedural motions.
  bool motion_camera_schedule = true;

  // The ground truth's visibility (docs/GROUND_TRUTH.md): an extremity is visible when its tip
  // stands at least this share of the subject's standing height in the image (projected at the
  // hips' depth) away from the rest of the body. 0 gives version 1's overlap rule. In [0, 0.5].
  double visibility_margin = kDefaultVisibilityMargin;

  // "Real conditions" (noise.h): when any strength is > 0, <view>/masks holds the noisy
  // segmentation and <view>/clean the perfect one; truth and regions always come from the
  // clean render. Seeded per (seed, view, frame).
  NoiseOptions noise;
  // <view>/frames/frame_NNNNN.png: the person over a textured room (appearance.h), and
  // <view>/background.png, the empty room lit as frame 0 (always lossless). The appearance's
  // frame_rate_hz is set from frame_rate_hz above. A dressed person (appearance.skin) gets the
  // frame's part image (part_image.h). With the mask noise's shadow on and no shadow of the
  // appearance's own, the colour frames darken the noise's shadow pixels to 0.6.
  bool rgb = false;
  AppearanceOptions appearance;
  // <view>/video.avi (or .mp4): the RGB frames with `rgb`, else the masks.
  bool video = false;
  VideoFormat codec = VideoFormat::kFfv1;
  int mjpg_quality = 75;  // [0, 100], JPEG quality of kMjpg (OpenCV's own MJPEG encoder)

  // Ok, or InvalidArgument naming the field (frame rate, counts, body, camera, a BVH without a
  // bone map, an unknown motion, appearance options, a codec without video).
  Status Validate() const;
};

// Called after every rendered frame; return false to stop (RenderSequence then returns
// Cancelled).
using SequenceProgress = std::function<bool(int frames_done, int frames_total)>;

// Renders `options` into `out` (created if needed) as docs/GROUND_TRUTH.md lays out:
// <view>/masks/mask_NNNNN.png, <view>/regions/regions_NNNNN.png, <view>/truth.json, and
// sequence.json (plus <view>/clean, <view>/frames and <view>/video.avi as options ask). Every file is written atomically; sequence.json is written last, so a folder
// without it is an interrupted render. Errors name the file or the option.
Status RenderSequence(const SequenceOptions& options, const std::filesystem::path& out,
                      const SequenceProgress& progress = {});

}  // namespace geomocap::synth
