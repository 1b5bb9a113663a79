// The thesis's error metric (2.3.4, 2.4.4, 3.5; docs/GROUND_TRUTH.md) for a labelled track,
// and the extraction-stage scores for a candidate dump.
//
// Label level, per label and frame (thesis Tables 2.3 and 3.1), against the label's region
// dilated by the tolerance:
//   - label error:      the label is present but outside its region;
//   - missed detection: the extremity is visible but the label is absent;
//   - otherwise correct (a present label inside its region, visible or not; an absent label
//     of a hidden extremity).
// Error rate = (label errors + missed detections) / frames, where frames are all frames of the
// truth (a frame without track rows has every label absent); the average error rate is the mean
// of the five per-label rates.
//
// Class level forgives left/right swaps. The classes are head {head}, hands {left_hand,
// right_hand} and feet {left_foot, right_foot}; for a label L whose class partner is P (the
// head has none, so its class level equals its label level), per frame, at most one error:
//   - label error:      L is present and lies in neither L's nor P's region;
//   - else missed detection: L's extremity is visible and neither label L nor label P
//     (whichever are present) lies in L's region;
//   - otherwise correct.
// So a swap (L in P's region and P in L's region) costs two label errors and no class error;
// one hand labelled twice (L and P both in L's region, P's hand visible) costs P a missed
// detection; a lone L placed on P's visible hand while L's own hand is visible costs L a missed
// detection (one hand is not found), not a label error. Every class-level error is also a
// label-level error of the same label and frame, so the class rate never exceeds the label rate.
//
// Swap events (left/right identity flips, relative to the truth): for each pair (hands, feet)
// and frame, the pair's orientation is +1 when its labels sit on their own sides (a label in
// its own region and not its partner's, and no label contradicting it), -1 when they sit on
// the opposite sides, and undetermined otherwise (labels absent, outside both regions, in both,
// or contradicting each other). A swap event is a frame whose orientation is determined and
// opposite to the pair's previous determined one: an exchange between consecutive frames, or
// across frames where the pair could not be told. Reported per 100 truth frames (hands + feet).
//
// The oracle (eval/oracle.h) gives the floor a labeller reaches on the candidates it was
// given; with it, every rate has an oracle rate and a loss = rate - oracle rate beside it.
//
// "Inside a region with tolerance t" means: the label's position rounded to the nearest pixel is
// within Euclidean distance t of a pixel carrying the region's bit, i.e. inside the region
// dilated by a disc of radius t. Positions outside the image can still be within t of it.
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/eval/ground_truth.h"
#include "geomocap/eval/track_csv.h"

namespace geomocap::eval {

struct EvalOptions {
  // Region dilation radius in image pixels. The default 2 px absorbs the rasterisation and
  // contour-tracing offsets of a correct label (a contour pixel of a noisy mask can sit a pixel
  // or two off the clean region) without forgiving a label on the wrong limb segment.
  double tolerance_px = 2.0;
  // Labels to score (kLabelNames order). An unscored label (the feet of a wheelchair user,
  // thesis Table 3.6 "-") reports NaN rates and stays out of the averages.
  std::array<bool, kNumLabels> scored{true, true, true, true, true};

  // False (with a reason) when tolerance_px is negative, not finite or above 100 px, or when no
  // label is scored.
  bool IsValid(std::string* error) const;
};

// True when `p` lies inside the region of `label` (bit 1 << label) dilated by `tolerance_px`.
bool InsideRegion(const RegionMask& regions, int label, ImagePoint p, double tolerance_px);

enum class Outcome { kCorrect, kLabelError, kMissedDetection };

// The outcomes of one frame (for tests and tools that list the failing frames).
struct FrameOutcome {
  std::array<Outcome, kNumLabels> label_level{};
  std::array<Outcome, kNumLabels> class_level{};
  // Pixels from the label to its tip when present and visible, else NaN.
  std::array<double, kNumLabels> distance_px{};
};

// Scores one frame. `track` may be null (no rows in this frame). Precondition: regions.Validate().
FrameOutcome ScoreFrame(const TruthFrame& truth, const RegionMask& regions, const TrackFrame* track,
                        double tolerance_px);

struct LabelScore {
  int frames = 0;                   // truth frames scored
  int visible_frames = 0;           // frames where the extremity is visible
  int label_errors = 0;
  int missed_detections = 0;
  bool scored = true;               // false: EvalOptions::scored left it out (rates are NaN)
  double error_rate_percent = 0;    // 100 * (label_errors + missed_detections) / frames
  int class_label_errors = 0;
  int class_missed_detections = 0;
  double class_error_rate_percent = 0;
  int distance_samples = 0;         // present labels of visible extremities
  double median_distance_px = std::numeric_limits<double>::quiet_NaN();  // NaN without samples
  // With an oracle (EvaluateTrackWithOracle), else NaN: the oracle's rates on the same
  // candidates and the labeller's loss, error_rate_percent - oracle_error_rate_percent.
  double oracle_error_rate_percent = std::numeric_limits<double>::quiet_NaN();
  double oracle_class_error_rate_percent = std::numeric_limits<double>::quiet_NaN();
  double loss_percent = std::numeric_limits<double>::quiet_NaN();
};

// Left/right identity flips of the two pairs (the rule above).
struct SwapScore {
  int hands = 0;                    // swap events of left_hand / right_hand
  int feet = 0;                     // of left_foot / right_foot
  bool hands_scored = true;         // false when a label of the pair is not scored
  bool feet_scored = true;
  double per_100_frames = 0;        // 100 * (hands + feet) / frames (scored pairs only)
};

struct EvalReport {
  std::string view;                 // from truth.json
  int frames = 0;                   // truth frames
  int track_frames = 0;             // frames with at least one label row
  double tolerance_px = 0;
  std::array<LabelScore, kNumLabels> labels{};  // kLabelNames order
  int label_errors = 0;             // sums over the labels
  int missed_detections = 0;
  double average_error_rate_percent = 0;        // mean of the scored label rates (thesis tables)
  double average_class_error_rate_percent = 0;  // mean of the scored class-level rates
  double median_distance_px = std::numeric_limits<double>::quiet_NaN();  // over all labels' samples
  SwapScore swaps;
  // Which truth scored it (GroundTruth::version, VisibilityRuleName).
  int truth_version = 0;
  std::string visibility_rule;
  // The oracle on the candidates the labeller saw (EvaluateTrackWithOracle), else false/NaN.
  bool has_oracle = false;
  std::string oracle_source;        // the candidate dump, for reports
  double average_oracle_error_rate_percent = std::numeric_limits<double>::quiet_NaN();
  double average_oracle_class_error_rate_percent = std::numeric_limits<double>::quiet_NaN();
  double average_loss_percent = std::numeric_limits<double>::quiet_NaN();  // average - oracle average
  std::vector<std::string> warnings;
};

// Fills `report`'s oracle fields from `oracle`, the oracle track's report on the same truth
// and options (loss = report's rate - oracle's, per label and on average).
void AttachOracle(const EvalReport& oracle, const std::string& source, EvalReport* report);

// Accumulates frames one at a time, so that a long sequence never holds all its region masks.
class TrackScorer {
 public:
  explicit TrackScorer(const EvalOptions& options);
  void Add(const TruthFrame& truth, const RegionMask& regions, const TrackFrame* track);
  EvalReport Finish() const;

 private:
  EvalOptions options_;
  EvalReport report_;
  std::array<std::vector<double>, kNumLabels> distances_;
  std::array<int, 2> last_orientation_{};  // hands, feet: the last determined orientation (0: none yet)
};

// A pair's orientation in one frame (the swap rule above): +1 own sides, -1 exchanged, 0
// undetermined. `left` and `right` are kLeftHand/kRightHand or kLeftFoot/kRightFoot.
int PairOrientation(const RegionMask& regions, const TrackFrame* track, int left, int right, double tolerance_px);

struct CandidateLabelScore {
  int visible_frames = 0;           // frames where the extremity is visible
  int detected = 0;                 // of those, frames with >= 1 candidate inside its region
  double detected_percent = std::numeric_limits<double>::quiet_NaN();  // NaN when never visible
};

// The extraction stage alone (thesis 2.3.4): does some candidate reach every visible extremity,
// and how many candidates are noise?
struct CandidateReport {
  std::string view;
  int frames = 0;                   // truth frames; frames without candidate rows have none
  double tolerance_px = 0;
  std::array<CandidateLabelScore, kNumLabels> labels{};
  int visible_total = 0;            // sums over the labels
  int detected_total = 0;
  double detected_percent = std::numeric_limits<double>::quiet_NaN();  // detected / visible
  long candidates = 0;
  long candidates_outside = 0;      // candidates in no region (any of the five bits)
  double outside_percent = std::numeric_limits<double>::quiet_NaN();  // NaN without candidates
  double mean_candidates_per_frame = 0;  // candidates / frames
  // The oracle labelling of these candidates (eval/oracle.h) scored as a track: its error
  // rates are the floor of any labeller given them (oracle.average_error_rate_percent).
  EvalReport oracle;
};

class CandidateScorer {
 public:
  explicit CandidateScorer(const EvalOptions& options);
  // `candidates` may be null (no rows in this frame).
  void Add(const TruthFrame& truth, const RegionMask& regions, const FrameCandidates* candidates);
  CandidateReport Finish() const;

 private:
  EvalOptions options_;
  CandidateReport report_;
  TrackScorer oracle_;
};

// Scores `track` against the view folder `view_dir` (truth.json + regions/), reading one region
// mask at a time. Errors: bad options, unreadable truth or regions (naming the file), and track
// frames that the truth does not have ("track.csv: track frame 7 is not in the ground truth
// (frames 0-3, 4 frames in 'view/truth.json')", the prefix being track.source).
StatusOr<EvalReport> EvaluateTrack(const std::filesystem::path& view_dir, const Track& track,
                                   const EvalOptions& options);

// The same for a candidate dump (io::ReadCandidatesCsv); `source` names it in messages.
StatusOr<CandidateReport> EvaluateCandidates(const std::filesystem::path& view_dir,
                                             const std::vector<FrameCandidates>& candidates,
                                             const EvalOptions& options, const std::string& source = "");

// EvaluateTrack with the oracle on `candidates`, the candidates the labeller saw (the same
// frames; a frame without rows has none): the report's oracle rates and losses are filled.
// Errors: those of EvaluateTrack, and candidate frames the truth does not have (named by
// `candidates_source`). A warning when fewer than half of the track's labels sit on a
// candidate (within 1 px): the dump is probably not the one the track came from.
StatusOr<EvalReport> EvaluateTrackWithOracle(const std::filesystem::path& view_dir, const Track& track,
                                             const std::vector<FrameCandidates>& candidates, const EvalOptions& options,
                                             const std::string& candidates_source);

}  // namespace geomocap::eval
