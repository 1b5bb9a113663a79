#include "geomocap/pipeline/capture_session.h"

#include <algorithm>
#include <exception>
#include <optional>
#include <utility>

namespace geomocap::pipeline {
namespace {

// One view's frames in capture order: those read to learn its background first (replayed, each
// released as it is captured), then the source's.
struct ViewReader {
  media::FrameSource* source = nullptr;
  std::vector<cv::Mat> replay;
  std::vector<int> replay_index;
  size_t next_replay = 0;

  StatusOr<bool> Next(cv::Mat* frame, int* index) {
    if (next_replay < replay.size()) {
      *frame = std::move(replay[next_replay]);
      *index = replay_index[next_replay];
      ++next_replay;
      return true;
    }
    return source->Next(frame, index);
  }
};

bool Cancelled(const CaptureJob& job) { return job.cancelled && job.cancelled(); }

Status CancelledAfter(long frames) { return CancelledError("capture: cancelled after " + std::to_string(frames) + " frames"); }

Status ValidateJob(const CaptureJob& job) {
  if (job.front.source == nullptr) return InvalidArgumentError("capture: no front source");
  if (job.rig == nullptr || job.map == nullptr) return InvalidArgumentError("capture: no rig or bone map");
  if (!(job.fps >= 0)) return InvalidArgumentError("capture: fps must be 0 (the video's) or positive");
  std::string error;
  if (!job.background.IsValid(&error)) return InvalidArgumentError("capture: background: " + error);
  return Status::Ok();
}

// View `v`'s background (0 front, 1 side): its plate; the take's empty first frames, skipped by
// every view; or the median of its first frames, which it then replays.
Status SetUpBackground(const CaptureJob& job, int v, CaptureRunner* runner, ViewReader* reader) {
  const CaptureView& view = v == 0 ? job.front : job.side;
  const cv::Size size = view.source->info().size;
  const int empty = job.background.empty_frames;
  if (!view.plate.empty()) {
    if (view.plate.size() != size) {
      return DataError("background '" + view.plate_name + "': size " + std::to_string(view.plate.cols) + "x" +
                       std::to_string(view.plate.rows) + " differs from the video's " + std::to_string(size.width) + "x" +
                       std::to_string(size.height) + " ('" + view.name + "')");
    }
    GEOMOCAP_RETURN_IF_ERROR(runner->SetBackground(v, view.plate));
    if (empty == 0) return Status::Ok();
  }
  const int n = empty > 0 ? empty : job.background.learn_frames;
  std::vector<cv::Mat> frames;
  std::vector<int> indices;
  cv::Mat f;
  for (int k = 0; k < n; ++k) {
    if (Cancelled(job)) return CancelledAfter(0);
    int index = 0;
    GEOMOCAP_ASSIGN_OR_RETURN(const bool more, view.source->Next(&f, &index));
    if (!more) break;
    indices.push_back(index);
    if (view.plate.empty()) frames.push_back(f.clone());
  }
  if (indices.empty()) return DataError("'" + view.name + "': no frame to learn the background from");
  if (empty > 0 && static_cast<int>(indices.size()) < empty) {
    return DataError("'" + view.name + "': its first " + std::to_string(empty) + " frames were to show the empty scene, but it has only " +
                     std::to_string(indices.size()) + " frames");
  }
  if (!view.plate.empty()) return Status::Ok();
  GEOMOCAP_RETURN_IF_ERROR(runner->LearnBackground(v, frames));
  if (empty == 0) {
    reader->replay = std::move(frames);
    reader->replay_index = std::move(indices);
  }
  return Status::Ok();
}

// What the sink is shown of the frame just pushed.
CaptureFrame SinkFrame(const CaptureRunner& runner, int index, long position, const cv::Mat (&frames)[2], bool two_views,
                       const std::vector<PoseFrame>& poses, const CaptureFrameQuality& quality) {
  CaptureFrame f;
  f.frame = index;
  f.position = position;
  f.front = &frames[0];
  f.front_view = &runner.front();
  f.front_labels = &runner.front_labels();
  if (two_views) {
    f.side = &frames[1];
    f.side_view = &runner.side();
    f.side_labels = &runner.side_labels();
  }
  f.points = &runner.points();
  f.poses = poses;
  f.quality = &quality;
  f.runner = &runner;
  return f;
}

// A person who walks in late or leaves early: the clip covers the frames that had one (gaps
// inside stay, flagged, so that clip time is video time). Returns the frames kept.
std::pair<int, int> TrimmedFrames(CaptureSummary* summary) {
  const auto& q = summary->frames;
  auto first = std::find_if(q.begin(), q.end(), [](const auto& x) { return !x.lost(); });
  auto last = std::find_if(q.rbegin(), q.rend(), [](const auto& x) { return !x.lost(); });
  const int begin = first->frame, end = last->frame;
  if (begin != q.front().frame || end != q.back().frame) {
    summary->warnings.push_back(
        "no person in frames " + (begin != q.front().frame ? std::to_string(q.front().frame) + "-" + std::to_string(begin - 1) : "") +
        (begin != q.front().frame && end != q.back().frame ? " and " : "") +
        (end != q.back().frame ? std::to_string(end + 1) + "-" + std::to_string(q.back().frame) : "") + ": the clip covers frames " +
        std::to_string(begin) + "-" + std::to_string(end));
  }
  return {begin, end};
}

// `*at` follows the work ("frame 12"), for the messages of exceptions.
Status Run(const CaptureJob& job, CaptureSink* sink, CaptureResult* result, std::string* at) {
  GEOMOCAP_RETURN_IF_ERROR(ValidateJob(job));
  const bool two_views = job.side.source != nullptr;
  CaptureOptions options = job.options;
  options.pose.frame_rate_hz = CaptureFps(job.fps, job.front.source->info());  // the pose's speeds are per second
  GEOMOCAP_ASSIGN_OR_RETURN(CaptureRunner runner, CaptureRunner::Create(*job.rig, *job.map, options, two_views));
  ViewReader front, side;
  front.source = job.front.source;
  side.source = job.side.source;
  GEOMOCAP_RETURN_IF_ERROR(SetUpBackground(job, 0, &runner, &front));
  if (two_views) GEOMOCAP_RETURN_IF_ERROR(SetUpBackground(job, 1, &runner, &side));

  const media::FrameSourceInfo& info = job.front.source->info();
  const double fps = CaptureFps(job.fps, info);
  CaptureSummary& summary = result->summary;
  summary.input = job.front.name;
  summary.side_input = two_views ? job.side.name : "";
  summary.fps = fps;
  // Room for the frames the container announces, within reason (a bad header can announce
  // anything): 2^18 frames is about three hours at 25 fps, some 55 MB of tables.
  const long expected = info.frame_count > 0 ? info.frame_count - job.background.empty_frames : 0;
  const long reserve = std::clamp(expected, 0L, 1L << 18);
  summary.frames.reserve(static_cast<size_t>(reserve));
  // The poses go into the clip as they are solved, so that an hour's are held once. Made at the
  // first pose: the poser's skeleton is final then (its proportions fitted).
  std::optional<CaptureClipBuilder> builder;
  auto append = [&](std::vector<PoseFrame>* poses) {
    if (!job.make_clip) return;
    for (PoseFrame& p : *poses) {
      if (!builder) {
        builder.emplace(runner.poser().skeleton(), 1.0 / fps, job.options.residual_scale_m);
        builder->Reserve(reserve);
      }
      builder->Append(std::move(p));
    }
  };

  std::vector<PoseFrame> ready;
  cv::Mat frames[2];
  int index = 0, side_index = 0;
  long done = 0;
  for (;; ++done) {
    if (Cancelled(job)) return CancelledAfter(done);
    GEOMOCAP_ASSIGN_OR_RETURN(const bool more, front.Next(&frames[0], &index));
    if (!more) break;
    *at = "frame " + std::to_string(index);
    if (two_views) {
      GEOMOCAP_ASSIGN_OR_RETURN(const bool side_more, side.Next(&frames[1], &side_index));
      if (!side_more) {
        const std::string what = "the side video '" + job.side.name + "' ended at frame " + std::to_string(index);
        if (job.side_end == SideVideoEnd::kError) return DataError(what + ", before the front video '" + job.front.name + "'");
        summary.warnings.push_back(what + "; the front video's later frames were not captured");
        result->side_ended_at = index;
        break;
      }
    }
    ready.clear();
    CaptureFrameQuality quality;
    if (Status s = runner.Push(index, frames[0], two_views ? frames[1] : cv::Mat(), &ready, &quality); !s.ok()) {
      return s.WithContext("'" + job.front.name + "' frame " + std::to_string(index) + ": ");
    }
    summary.frames.push_back(quality);
    if (sink != nullptr) GEOMOCAP_RETURN_IF_ERROR(sink->OnFrame(SinkFrame(runner, index, done, frames, two_views, ready, summary.frames.back())));
    append(&ready);
  }
  *at = "after the last frame";
  if (done == 0) {
    return DataError("'" + job.front.name + "': no frame to capture" + (job.background.empty_frames > 0 ? " after the background frames" : ""));
  }
  if (two_views && result->side_ended_at < 0) {
    // The front video ended first: the take is the front's, and the side's later frames are
    // said to be left out.
    GEOMOCAP_ASSIGN_OR_RETURN(const bool side_more, side.Next(&frames[1], &side_index));
    if (side_more) {
      summary.warnings.push_back("the side video '" + job.side.name + "' goes on after the front video's last frame (" + std::to_string(summary.frames.back().frame) +
                                 "); its later frames were not captured");
    }
  }
  ready.clear();
  GEOMOCAP_RETURN_IF_ERROR(runner.Finish(&ready));
  if (sink != nullptr) GEOMOCAP_RETURN_IF_ERROR(sink->OnFinish(ready));
  append(&ready);
  for (const std::string& w : job.front.source->warnings()) summary.warnings.push_back(w);
  if (two_views) {
    for (const std::string& w : job.side.source->warnings()) summary.warnings.push_back(w);
  }
  if (summary.lost_frames() == static_cast<long>(summary.frames.size())) {
    return DataError("'" + job.front.name + "': no person was found in any of its " + std::to_string(done) +
                     " frames (is the background right?)");
  }
  result->limits = runner.poser().limits();
  GEOMOCAP_ASSIGN_OR_RETURN(result->character,
                            retarget::MakeCharacter(runner.poser().skeleton(), rig::RestPose(runner.poser().skeleton()), *job.map));
  if (!job.make_clip) return Status::Ok();
  if (!builder) return InternalError("capture: '" + job.front.name + "': no pose was solved");

  const auto [begin, end] = TrimmedFrames(&summary);
  builder->KeepFrames(begin, end);
  result->first_frame = begin;
  result->last_frame = end;
  if (Cancelled(job)) return CancelledAfter(done);
  rig::Clip clip = builder->Release();
  if (job.keep_solved_clip) result->solved_clip = clip;
  GEOMOCAP_RETURN_IF_ERROR(CleanUpClip(result->character, result->limits, job.cleanup, &clip, &summary.cleanup));
  if (Cancelled(job)) return CancelledAfter(done);
  result->clip = std::move(clip);
  return Status::Ok();
}

}  // namespace

bool BackgroundPolicy::IsValid(std::string* error) const {
  if (empty_frames < 0) {
    *error = "empty_frames must not be negative";
    return false;
  }
  if (empty_frames == 0 && (learn_frames < 1 || learn_frames > 1000)) {
    *error = "learn_frames must be in [1, 1000]";
    return false;
  }
  return true;
}

Status CaptureSink::OnFinish(std::span<const PoseFrame>) { return Status::Ok(); }

double CaptureFps(double requested, const media::FrameSourceInfo& front) {
  return requested > 0 ? requested : front.fps > 0 ? front.fps : 30.0;
}

Status Capture(const CaptureJob& job, CaptureSink* sink, CaptureResult* result) {
  *result = CaptureResult{};
  Status status;
  std::string at = "before the first frame";
  try {
    status = Run(job, sink, result, &at);
  } catch (const std::exception& e) {
    status = InternalError("capture: '" + job.front.name + "' " + at + ": " + e.what());
  }
  if (!status.ok()) {
    result->clip = rig::Clip{};
    result->solved_clip = rig::Clip{};
    result->first_frame = result->last_frame = -1;
  }
  return status;
}

}  // namespace geomocap::pipeline
