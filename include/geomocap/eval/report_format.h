// Text forms of the evaluation reports: Markdown laid out like the thesis's error tables
// (Table 3.1, transposed: one row per label plus the average, so that more columns fit), and
// JSON with the same numbers for batch runs.
//
// JSON layout (rates in percent, distances in image pixels; a value that does not exist, such
// as the median distance of a label never present, is null):
//   {"kind": "track", "view": "front", "frames": 3, "track_frames": 2, "tolerance_px": 2,
//    "labels": {"head": {"scored", "frames", "visible_frames", "label_errors", "missed_detections",
//                        "error_rate_percent", "class_label_errors", "class_missed_detections",
//                        "class_error_rate_percent", "distance_samples", "median_distance_px",
//                        "oracle_error_rate_percent", "oracle_class_error_rate_percent",
//                        "loss_percent"}, ...},
//    "average": {"label_errors", "missed_detections", "error_rate_percent",
//                "class_error_rate_percent", "median_distance_px", "oracle_error_rate_percent",
//                "oracle_class_error_rate_percent", "loss_percent"},
//    "swaps": {"hands", "feet" (null when the pair is not scored), "per_100_frames"},
//    "oracle": {"candidates": "<dump>"} or null (then every oracle and loss value is null),
//    "truth": {"version": 2, "visibility": "protrusion" | "overlap"},
//    "warnings": [...]}
//   {"kind": "candidates", "view", "frames", "tolerance_px",
//    "labels": {"head": {"visible_frames", "detected", "detected_percent"}, ...},
//    "overall": {"visible_frames", "detected", "detected_percent", "candidates",
//                "candidates_outside", "outside_percent", "mean_candidates_per_frame",
//                "oracle_error_rate_percent", "oracle_class_error_rate_percent"},
//    "oracle": {the oracle labelling's report, "kind": "track", as above}}
#pragma once

#include <string>

#include "geomocap/eval/metric.h"

namespace geomocap::eval {

std::string FormatMarkdown(const EvalReport& report);
std::string FormatMarkdown(const CandidateReport& report);

// Pretty-printed (2-space indent), ending with a newline.
std::string FormatJson(const EvalReport& report);
std::string FormatJson(const CandidateReport& report);

}  // namespace geomocap::eval
