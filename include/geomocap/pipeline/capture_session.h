// One capture session, video to clip, as one library call (the shape of ozz's jobs and of Ceres's
// Solve(options, problem, summary)): every front end runs this chain and no other.
// `geomocap capture` wraps it in argument parsing and writers, `geomocap roundtrip` renders its
// input and then calls it (so the accuracy it reports is the chain users run), `geomocap batch
// capture` calls it once per clip on in-process workers, and bench/capture_bench times it.
//
//   front (+ side) media::FrameSource
//     --background: a plate | the take's first N frames (empty scene, not captured)
//                   | the median of the first N frames, which are then replayed and captured
//     --CaptureRunner::Push, one frame at a time (segment, label, fuse, pose)--> CaptureSink
//     --CaptureClipBuilder (poses as solved)--> frames without a person trimmed at both ends
//     --CleanUpClip (smoothing, ground plane, foot locking)--> CaptureResult
//
// Streaming as capture.h says: no frame is kept (the replayed background frames excepted, and
// only until they are captured), so memory grows with the video only by the clip and the
// per-frame quality flags. Nothing is written to disk here: the caller writes the result (the
// CLI commits its outputs all or none), or takes the poses from the sink as they are solved.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "geomocap/core/status.h"
#include "geomocap/media/frame_source.h"
#include "geomocap/pipeline/capture.h"
#include "geomocap/retarget/retarget.h"
#include "geomocap/rig/rig_json.h"

namespace geomocap::pipeline {

// One camera's input.
struct CaptureView {
  media::FrameSource* source = nullptr;  // not owned; null: no such view (no side: one camera)
  std::string name;                      // the input as the user named it: messages, the report
  // The empty scene, BGR CV_8UC3 of the source's frame size; empty: learnt from the video's
  // own first frames (BackgroundPolicy).
  cv::Mat plate;
  std::string plate_name;  // the plate's file, for messages
};

// How a view without a plate learns its background (segment::Segmenter::LearnBackground).
struct BackgroundPolicy {
  // > 0: the take's first `empty_frames` frames show the empty scene. They are the background
  // of every view without a plate, and no view captures them (a view with a plate skips them
  // too, so that the views' frames stay paired). A video shorter than that is a DataError.
  int empty_frames = 0;
  // empty_frames == 0: the per-pixel median of the view's first `learn_frames` frames (the
  // person must move through them); those frames are then replayed and captured like the rest.
  int learn_frames = segment::SegmentOptions{}.background_frames;
  bool IsValid(std::string* error) const;
};

// When the side video ends before the front one. Either way it is never silent. (When the front
// video ends first the take ends with it, and a warning says the side video goes on.)
enum class SideVideoEnd {
  // The capture stops at the last frame both views have: CaptureResult::side_ended_at is set
  // and a warning naming the side video and the frame goes into the summary (and the report).
  kTrim,
  // A DataError naming the side video and the frame.
  kError,
};

struct CaptureJob {
  CaptureView front, side;
  BackgroundPolicy background;
  // The rig posed and its roles (rigs/vitruvian.json, rigs/maps/vitruvian.json); not owned.
  const rig::RigDefinition* rig = nullptr;
  const rig::BoneMap* map = nullptr;
  // Segmentation, tracking and pose; the subject's height is options.pose.height_m (metres).
  // options.pose.one_camera is set from the views given.
  CaptureOptions options;
  CleanupOptions cleanup;  // on the whole clip at the end
  // The clip's frame rate (Hz); 0: the front source's, else 30 (CaptureFps). The clean-up's
  // cut-offs must suit it (SetSmoothing clamps them to 40 % of it).
  double fps = 0;
  SideVideoEnd side_end = SideVideoEnd::kTrim;
  // false: no clip and no clean-up (the poses reach only the sink, for a live stream); memory
  // then grows by the per-frame quality flags alone.
  bool make_clip = true;
  // result->solved_clip: the clip as solved, trimmed but before the clean-up (roundtrip
  // measures foot locking on it). Twice the clip's memory.
  bool keep_solved_clip = false;
  // Polled before every frame is read (background frames included) and between the stages that
  // follow the last frame; once true the capture returns a Cancelled status and nothing else.
  std::function<bool()> cancelled;
};

// What the sink sees of one captured frame. Pointers valid during the call only.
struct CaptureFrame {
  int frame = -1;     // the input's frame index
  long position = 0;  // frames captured before this one (0 for the first)
  const cv::Mat* front = nullptr;  // as decoded, BGR CV_8UC3
  const cv::Mat* side = nullptr;   // null with one camera
  const CaptureViewFrame* front_view = nullptr;  // mask (255 = person) and segmentation report
  const CaptureViewFrame* side_view = nullptr;   // null with one camera
  const label::TrackedFrame* front_labels = nullptr;
  const label::TrackedFrame* side_labels = nullptr;  // null with one camera
  const fusion::TrackedFrame3d* points = nullptr;    // the fused 3D crucial points
  // The poses solved by this frame's push, in frame order: this frame's own, or none while the
  // poser buffers frames to fit the limb proportions (Pose3dOptions::proportion_frames), then
  // those all at once. Before the clip's trimming and clean-up, on runner->poser().skeleton().
  std::span<const PoseFrame> poses;
  const CaptureFrameQuality* quality = nullptr;
  const CaptureRunner* runner = nullptr;  // everything above and more (DrawCaptureOverlay)
};

// The per-frame hook: overlays, progress, live streaming. Called on Capture's thread, every
// captured frame in order; an error stops the capture and is returned naming the frame.
class CaptureSink {
 public:
  virtual ~CaptureSink() = default;
  virtual Status OnFrame(const CaptureFrame& frame) = 0;
  // The poses still buffered when the video ends (a clip shorter than proportion_frames).
  virtual Status OnFinish(std::span<const PoseFrame> poses);
};

struct CaptureResult {
  // On the posed rig (metres, Y up), cleaned up; frames first_frame..last_frame of the input
  // (a person who walks in late or leaves early: the frames without one at either end are
  // trimmed and a warning says so; gaps inside stay, flagged, so that clip time is video time).
  // The confidence is scaled by each frame's IK residual (MakeCaptureClip). Empty when
  // !job.make_clip.
  rig::Clip clip;
  rig::Clip solved_clip;  // job.keep_solved_clip: the same frames before the clean-up
  retarget::Character character;  // the posed rig as a character: for retargeting, checks
  std::vector<rig::JointLimits> limits;  // the rig's, parallel to its joints
  int first_frame = -1, last_frame = -1;  // the input frames the clip covers
  // The side video's last frame index + 1 when it ended first (SideVideoEnd::kTrim); -1 else.
  int side_ended_at = -1;
  // Inputs, fps, every captured frame's quality flags (the report), the clean-up's figures,
  // warnings (the decoders', the trimming's, the side video's end).
  CaptureSummary summary;
};

// The clip's frame rate for `requested` (Hz, 0: unset) and the front source: requested, else
// the container's, else 30.
double CaptureFps(double requested, const media::FrameSourceInfo& front);

// Runs the session. Errors name the input, the frame and the stage: a bad job (InvalidArgument),
// an unreadable frame, a plate of another size, a video shorter than its empty frames, no
// frame, no person in any frame (DataError), cancellation (Cancelled), the sink's own errors.
// No exception escapes (an OpenCV or library exception becomes an Internal status naming the
// frame). On error the result has no clip; its summary keeps what was captured before the
// error (frames, warnings), for messages.
Status Capture(const CaptureJob& job, CaptureSink* sink, CaptureResult* result);

}  // namespace geomocap::pipeline
