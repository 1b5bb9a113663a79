#include "geomocap/eval/metric.h"

#include "geomocap/eval/oracle.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <map>

namespace geomocap::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The class partner of each label (-1: the head has none).
constexpr std::array<int, kNumLabels> kPartner = {-1, kRightHand, kLeftHand, kRightFoot, kLeftFoot};

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

double Percent(int part, int whole) { return whole > 0 ? 100.0 * part / whole : kNaN; }

// Frame number -> index into a sorted list; an error names the first frame the truth lacks.
template <typename Frames>
Status CheckFramesInTruth(const GroundTruth& truth, const std::filesystem::path& view_dir, const Frames& frames,
                          const std::string& source, const char* what) {
  size_t t = 0;
  for (const auto& f : frames) {
    while (t < truth.frames.size() && truth.frames[t].frame < f.frame) ++t;
    if (t == truth.frames.size() || truth.frames[t].frame != f.frame) {
      return DataError((source.empty() ? "" : source + ": ") + what + " frame " + std::to_string(f.frame) +
                       " is not in the ground truth (frames " + std::to_string(truth.frames.front().frame) + "-" +
                       std::to_string(truth.frames.back().frame) + ", " + std::to_string(truth.frames.size()) +
                       " frames in '" + (view_dir / "truth.json").string() + "')");
    }
  }
  return Status::Ok();
}

template <typename Frames>
Status CheckSorted(const Frames& frames, const std::string& source, const char* what) {
  for (size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].frame <= frames[i - 1].frame) {
      return InvalidArgumentError((source.empty() ? "" : source + ": ") + what + " frames must be strictly increasing (frame " +
                                  std::to_string(frames[i].frame) + " follows " +
                                  std::to_string(frames[i - 1].frame) + ")");
    }
  }
  return Status::Ok();
}

}  // namespace

bool EvalOptions::IsValid(std::string* error) const {
  if (!std::isfinite(tolerance_px) || tolerance_px < 0 || tolerance_px > 100) {
    if (error != nullptr) *error = "tolerance_px must be within [0, 100] pixels, got " + std::to_string(tolerance_px);
    return false;
  }
  if (std::none_of(scored.begin(), scored.end(), [](bool b) { return b; })) {
    if (error != nullptr) *error = "no label is scored";
    return false;
  }
  return true;
}

bool InsideRegion(const RegionMask& regions, int label, ImagePoint p, double tolerance_px) {
  assert(regions.Validate() && label >= 0 && label < kNumLabels);
  const auto bit = static_cast<uint8_t>(1u << label);
  const double cx = std::floor(static_cast<double>(p.x) + 0.5);
  const double cy = std::floor(static_cast<double>(p.y) + 0.5);
  const double r = std::floor(tolerance_px);
  // Clamp the search window to the image before converting: a far-off point is simply outside.
  const double x0 = std::max(cx - r, 0.0), x1 = std::min(cx + r, static_cast<double>(regions.width - 1));
  const double y0 = std::max(cy - r, 0.0), y1 = std::min(cy + r, static_cast<double>(regions.height - 1));
  if (x0 > x1 || y0 > y1) return false;
  const double t2 = tolerance_px * tolerance_px;
  for (int y = static_cast<int>(y0); y <= static_cast<int>(y1); ++y) {
    const double dy = y - cy;
    for (int x = static_cast<int>(x0); x <= static_cast<int>(x1); ++x) {
      const double dx = x - cx;
      if (dx * dx + dy * dy <= t2 && (regions.at(x, y) & bit) != 0) return true;
    }
  }
  return false;
}

FrameOutcome ScoreFrame(const TruthFrame& truth, const RegionMask& regions, const TrackFrame* track,
                        double tolerance_px) {
  FrameOutcome out;
  const auto present = [&](int k) { return track != nullptr && track->present[static_cast<size_t>(k)]; };
  const auto inside = [&](int label, int region) {
    return present(label) && InsideRegion(regions, region, track->position[static_cast<size_t>(label)], tolerance_px);
  };
  for (int k = 0; k < kNumLabels; ++k) {
    const auto ku = static_cast<size_t>(k);
    const bool visible = truth.visible[ku];
    const bool in_own = inside(k, k);
    Outcome label = Outcome::kCorrect;
    if (present(k) && !in_own) {
      label = Outcome::kLabelError;
    } else if (!present(k) && visible) {
      label = Outcome::kMissedDetection;
    }
    out.label_level[ku] = label;

    const int p = kPartner[ku];
    Outcome cls = label;
    if (p >= 0) {
      cls = Outcome::kCorrect;
      if (present(k) && !in_own && !inside(k, p)) {
        cls = Outcome::kLabelError;
      } else if (visible && !in_own && !inside(p, k)) {
        cls = Outcome::kMissedDetection;
      }
    }
    out.class_level[ku] = cls;

    out.distance_px[ku] = kNaN;
    if (present(k) && visible) {
      const ImagePoint a = track->position[ku];
      const ImagePoint b = truth.tips[ku];
      out.distance_px[ku] = std::hypot(static_cast<double>(a.x) - static_cast<double>(b.x), static_cast<double>(a.y) - static_cast<double>(b.y));
    }
  }
  return out;
}

int PairOrientation(const RegionMask& regions, const TrackFrame* track, int left, int right, double tolerance_px) {
  if (track == nullptr) return 0;
  // +1: the label is on its own side only; -1: on its partner's only; 0: neither or both.
  const auto vote = [&](int label, int own, int other) {
    if (!track->present[static_cast<size_t>(label)]) return 0;
    const ImagePoint p = track->position[static_cast<size_t>(label)];
    const bool in_own = InsideRegion(regions, own, p, tolerance_px);
    const bool in_other = InsideRegion(regions, other, p, tolerance_px);
    return in_own == in_other ? 0 : (in_own ? 1 : -1);
  };
  const int a = vote(left, left, right), b = vote(right, right, left);
  if (a != 0 && b != 0 && a != b) return 0;
  return a != 0 ? a : b;
}

TrackScorer::TrackScorer(const EvalOptions& options) : options_(options) {
  report_.tolerance_px = options.tolerance_px;
}

void TrackScorer::Add(const TruthFrame& truth, const RegionMask& regions, const TrackFrame* track) {
  assert(track == nullptr || track->frame == truth.frame);
  const FrameOutcome outcome = ScoreFrame(truth, regions, track, options_.tolerance_px);
  ++report_.frames;
  if (track != nullptr) ++report_.track_frames;
  for (size_t k = 0; k < kNumLabels; ++k) {
    LabelScore& s = report_.labels[k];
    ++s.frames;
    if (truth.visible[k]) ++s.visible_frames;
    if (outcome.label_level[k] == Outcome::kLabelError) ++s.label_errors;
    if (outcome.label_level[k] == Outcome::kMissedDetection) ++s.missed_detections;
    if (outcome.class_level[k] == Outcome::kLabelError) ++s.class_label_errors;
    if (outcome.class_level[k] == Outcome::kMissedDetection) ++s.class_missed_detections;
    if (!std::isnan(outcome.distance_px[k])) distances_[k].push_back(outcome.distance_px[k]);
  }
  constexpr std::array<std::array<int, 2>, 2> kPairs = {{{kLeftHand, kRightHand}, {kLeftFoot, kRightFoot}}};
  for (size_t pair = 0; pair < kPairs.size(); ++pair) {
    const int o = PairOrientation(regions, track, kPairs[pair][0], kPairs[pair][1], options_.tolerance_px);
    if (o == 0) continue;
    if (last_orientation_[pair] != 0 && o != last_orientation_[pair]) ++(pair == 0 ? report_.swaps.hands : report_.swaps.feet);
    last_orientation_[pair] = o;
  }
}

EvalReport TrackScorer::Finish() const {
  EvalReport r = report_;
  std::vector<double> all;
  double sum = 0, class_sum = 0;
  int scored = 0;
  for (size_t k = 0; k < kNumLabels; ++k) {
    LabelScore& s = r.labels[k];
    s.scored = options_.scored[k];
    if (!s.scored) {
      s = LabelScore{};
      s.scored = false;
      s.error_rate_percent = kNaN;
      s.class_error_rate_percent = kNaN;
      continue;
    }
    ++scored;
    s.error_rate_percent = s.frames > 0 ? Percent(s.label_errors + s.missed_detections, s.frames) : 0;
    s.class_error_rate_percent = s.frames > 0 ? Percent(s.class_label_errors + s.class_missed_detections, s.frames) : 0;
    s.distance_samples = static_cast<int>(distances_[k].size());
    s.median_distance_px = Median(distances_[k]);
    all.insert(all.end(), distances_[k].begin(), distances_[k].end());
    r.label_errors += s.label_errors;
    r.missed_detections += s.missed_detections;
    sum += s.error_rate_percent;
    class_sum += s.class_error_rate_percent;
  }
  r.average_error_rate_percent = scored > 0 ? sum / scored : kNaN;
  r.average_class_error_rate_percent = scored > 0 ? class_sum / scored : kNaN;
  r.median_distance_px = Median(std::move(all));
  SwapScore& w = r.swaps;
  w.hands_scored = options_.scored[kLeftHand] && options_.scored[kRightHand];
  w.feet_scored = options_.scored[kLeftFoot] && options_.scored[kRightFoot];
  if (!w.hands_scored) w.hands = 0;
  if (!w.feet_scored) w.feet = 0;
  w.per_100_frames = r.frames > 0 ? 100.0 * (w.hands + w.feet) / r.frames : 0;
  return r;
}

void AttachOracle(const EvalReport& oracle, const std::string& source, EvalReport* report) {
  report->has_oracle = true;
  report->oracle_source = source;
  for (size_t k = 0; k < kNumLabels; ++k) {
    LabelScore& s = report->labels[k];
    s.oracle_error_rate_percent = s.scored ? oracle.labels[k].error_rate_percent : kNaN;
    s.oracle_class_error_rate_percent = s.scored ? oracle.labels[k].class_error_rate_percent : kNaN;
    s.loss_percent = s.error_rate_percent - s.oracle_error_rate_percent;
  }
  report->average_oracle_error_rate_percent = oracle.average_error_rate_percent;
  report->average_oracle_class_error_rate_percent = oracle.average_class_error_rate_percent;
  report->average_loss_percent = report->average_error_rate_percent - oracle.average_error_rate_percent;
}

CandidateScorer::CandidateScorer(const EvalOptions& options) : options_(options), oracle_(options) {
  report_.tolerance_px = options.tolerance_px;
}

void CandidateScorer::Add(const TruthFrame& truth, const RegionMask& regions, const FrameCandidates* candidates) {
  assert(candidates == nullptr || candidates->frame == truth.frame);
  ++report_.frames;
  const std::vector<Candidate> none;
  const std::vector<Candidate>& list = candidates != nullptr ? candidates->candidates : none;
  for (int k = 0; k < kNumLabels; ++k) {
    if (!truth.visible[static_cast<size_t>(k)]) continue;
    CandidateLabelScore& s = report_.labels[static_cast<size_t>(k)];
    ++s.visible_frames;
    const bool found = std::any_of(list.begin(), list.end(), [&](const Candidate& c) {
      return InsideRegion(regions, k, c.position, options_.tolerance_px);
    });
    if (found) ++s.detected;
  }
  for (const Candidate& c : list) {
    ++report_.candidates;
    bool in_any = false;
    for (int k = 0; k < kNumLabels && !in_any; ++k) in_any = InsideRegion(regions, k, c.position, options_.tolerance_px);
    if (!in_any) ++report_.candidates_outside;
  }
  const TrackFrame best = OracleFrame(truth, regions, candidates, options_);
  oracle_.Add(truth, regions, &best);
}

CandidateReport CandidateScorer::Finish() const {
  CandidateReport r = report_;
  for (CandidateLabelScore& s : r.labels) {
    s.detected_percent = Percent(s.detected, s.visible_frames);
    r.visible_total += s.visible_frames;
    r.detected_total += s.detected;
  }
  r.detected_percent = Percent(r.detected_total, r.visible_total);
  r.outside_percent = r.candidates > 0 ? 100.0 * static_cast<double>(r.candidates_outside) / static_cast<double>(r.candidates) : kNaN;
  r.mean_candidates_per_frame = r.frames > 0 ? static_cast<double>(r.candidates) / r.frames : 0;
  r.oracle = oracle_.Finish();
  return r;
}

namespace {

// The truth's rule in the report, and a warning when it is version 1's.
void NoteTruth(const GroundTruth& truth, const std::filesystem::path& view_dir, EvalReport* report) {
  report->truth_version = truth.version;
  report->visibility_rule = VisibilityRuleName(truth.visibility);
  if (truth.visibility == VisibilityRule::kOverlap) {
    report->warnings.push_back((view_dir / "truth.json").string() +
                               ": version 1: 'visible' is the overlap rule (a hand laid against the body counts as "
                               "visible); render it again for the protrusion rule");
  }
}

// EvaluateTrack, and with `candidates` the oracle beside it.
StatusOr<EvalReport> ScoreTrack(const std::filesystem::path& view_dir, const Track& track,
                                const std::vector<FrameCandidates>* candidates, const EvalOptions& options,
                                const std::string& candidates_source) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  GEOMOCAP_RETURN_IF_ERROR(CheckSorted(track.frames, track.source, "track"));
  if (candidates != nullptr) GEOMOCAP_RETURN_IF_ERROR(CheckSorted(*candidates, candidates_source, "candidate"));
  GEOMOCAP_ASSIGN_OR_RETURN(const GroundTruth truth, ReadTruthJson(view_dir));
  GEOMOCAP_RETURN_IF_ERROR(CheckFramesInTruth(truth, view_dir, track.frames, track.source, "track"));
  if (candidates != nullptr) {
    GEOMOCAP_RETURN_IF_ERROR(CheckFramesInTruth(truth, view_dir, *candidates, candidates_source, "candidate"));
  }
  TrackScorer scorer(options), oracle(options);
  size_t next = 0, next_candidates = 0;
  long labels = 0, on_candidates = 0;
  for (const TruthFrame& frame : truth.frames) {
    GEOMOCAP_ASSIGN_OR_RETURN(const RegionMask regions,
                              ReadRegionMask(RegionMaskPath(view_dir, frame.frame), truth.image_width,
                                             truth.image_height));
    const TrackFrame* rows = nullptr;
    if (next < track.frames.size() && track.frames[next].frame == frame.frame) rows = &track.frames[next++];
    scorer.Add(frame, regions, rows);
    if (candidates == nullptr) continue;
    const FrameCandidates* seen = nullptr;
    if (next_candidates < candidates->size() && (*candidates)[next_candidates].frame == frame.frame) {
      seen = &(*candidates)[next_candidates++];
    }
    const TrackFrame best = OracleFrame(frame, regions, seen, options);
    oracle.Add(frame, regions, &best);
    for (int k = 0; rows != nullptr && k < kNumLabels; ++k) {
      if (!rows->present[static_cast<size_t>(k)]) continue;
      ++labels;
      const ImagePoint p = rows->position[static_cast<size_t>(k)];
      const bool hit = seen != nullptr && std::any_of(seen->candidates.begin(), seen->candidates.end(), [&](const Candidate& c) {
        return std::hypot(static_cast<double>(c.position.x) - static_cast<double>(p.x),
                          static_cast<double>(c.position.y) - static_cast<double>(p.y)) <= 1.0;
      });
      on_candidates += hit ? 1 : 0;
    }
  }
  EvalReport report = scorer.Finish();
  report.view = truth.view;
  report.warnings = track.warnings;
  NoteTruth(truth, view_dir, &report);
  if (candidates != nullptr) {
    AttachOracle(oracle.Finish(), candidates_source, &report);
    if (labels >= 10 && 2 * on_candidates < labels) {
      char share[32];
      std::snprintf(share, sizeof share, "%.0f", 100.0 * static_cast<double>(on_candidates) / static_cast<double>(labels));
      report.warnings.push_back((track.source.empty() ? std::string("the track") : track.source) + ": only " + share +
                                " % of its labels lie on a candidate of " +
                                (candidates_source.empty() ? std::string("the dump") : candidates_source) +
                                ": is it the dump the track was labelled from?");
    }
  }
  return report;
}

}  // namespace

StatusOr<EvalReport> EvaluateTrack(const std::filesystem::path& view_dir, const Track& track,
                                   const EvalOptions& options) {
  return ScoreTrack(view_dir, track, nullptr, options, "");
}

StatusOr<EvalReport> EvaluateTrackWithOracle(const std::filesystem::path& view_dir, const Track& track,
                                             const std::vector<FrameCandidates>& candidates, const EvalOptions& options,
                                             const std::string& candidates_source) {
  return ScoreTrack(view_dir, track, &candidates, options, candidates_source);
}

StatusOr<CandidateReport> EvaluateCandidates(const std::filesystem::path& view_dir,
                                             const std::vector<FrameCandidates>& candidates,
                                             const EvalOptions& options, const std::string& source) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  GEOMOCAP_RETURN_IF_ERROR(CheckSorted(candidates, source, "candidate"));
  GEOMOCAP_ASSIGN_OR_RETURN(const GroundTruth truth, ReadTruthJson(view_dir));
  GEOMOCAP_RETURN_IF_ERROR(CheckFramesInTruth(truth, view_dir, candidates, source, "candidate"));
  CandidateScorer scorer(options);
  size_t next = 0;
  for (const TruthFrame& frame : truth.frames) {
    GEOMOCAP_ASSIGN_OR_RETURN(const RegionMask regions,
                              ReadRegionMask(RegionMaskPath(view_dir, frame.frame), truth.image_width,
                                             truth.image_height));
    const FrameCandidates* rows = nullptr;
    if (next < candidates.size() && candidates[next].frame == frame.frame) rows = &candidates[next++];
    scorer.Add(frame, regions, rows);
  }
  CandidateReport report = scorer.Finish();
  report.view = truth.view;
  report.oracle.view = truth.view;
  NoteTruth(truth, view_dir, &report.oracle);
  return report;
}

}  // namespace geomocap::eval
