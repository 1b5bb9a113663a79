// The oracle labeller: the best labelling of a frame's crucial-point candidates that knows the
// ground truth. Scored with the thesis's metric (metric.h), its error rate is the floor any
// labeller reaches on those candidates, so a labeller's error splits into what extraction
// lost (the oracle's error) and what the labeller lost on top (its loss = error - oracle).
//
// Per frame, every scored label whose extremity is visible takes a candidate inside its
// region (dilated by the tolerance), each candidate serving at most one label: the assignment
// with the most labels placed and, among those, the least total distance from the candidates
// to their labels' tips (an exact minimum-cost assignment over <= 5 labels, not a greedy
// nearest-first choice, which can take a candidate a second label needed). A visible label
// with no candidate left in its region is absent (a missed detection, the floor's only error);
// hidden and unscored labels are absent (correct by the metric).
//
// It is the floor of labellers that put each label on a candidate of the frame and give a
// candidate at most one label. A labeller can beat it (a negative loss) only by placing a
// label off the candidates (a label held from an earlier frame that still lies in its region)
// or by giving one candidate two labels where two visible regions meet.
#pragma once

#include <string>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/eval/ground_truth.h"
#include "geomocap/eval/metric.h"
#include "geomocap/eval/track_csv.h"

namespace geomocap::eval {

// The oracle's labelling of one frame (`candidates` may be null: no candidates). Uses
// options.tolerance_px and options.scored. Precondition: regions.Validate().
TrackFrame OracleFrame(const TruthFrame& truth, const RegionMask& regions, const FrameCandidates* candidates,
                       const EvalOptions& options);

// The oracle over a sequence, from plain data: `truth` frames (increasing) with their region
// masks (`regions[i]` belongs to `truth[i]`), and the candidate frames (increasing; frames
// without candidates may be left out). The result holds the frames with at least one label,
// like a track read from a file, named `source`. Errors: bad options, sizes that disagree,
// candidate frames out of order or missing from the truth (named by `source`).
StatusOr<Track> OracleTrack(const std::vector<TruthFrame>& truth, const std::vector<RegionMask>& regions,
                            const std::vector<FrameCandidates>& candidates, const EvalOptions& options,
                            const std::string& source);

// Minimum-cost assignment of rows to distinct columns (rows <= columns): `cost` is row-major,
// rows x columns; returns the column of each row. The Hungarian method (Kuhn-Munkres with
// potentials), O(rows^2 columns). Exposed for its test against brute force.
std::vector<int> MinCostAssignment(const std::vector<double>& cost, int rows, int columns);

}  // namespace geomocap::eval
