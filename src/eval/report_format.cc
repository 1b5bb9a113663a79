#include "geomocap/eval/report_format.h"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace geomocap::eval {
namespace {

using ordered_json = nlohmann::ordered_json;

// Two decimals, "-" for a value that does not exist.
std::string Fixed(double v) {
  if (std::isnan(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

ordered_json Number(double v) { return std::isnan(v) ? ordered_json(nullptr) : ordered_json(v); }

std::string Title(const std::string& what, const std::string& view, int frames, double tolerance_px) {
  return "## " + what + (view.empty() ? "" : ", view " + view) + "\n\n" + std::to_string(frames) +
         " frames, regions dilated by " + Fixed(tolerance_px) + " px.\n\n";
}

}  // namespace

std::string FormatMarkdown(const EvalReport& r) {
  std::string s = Title("Error rates", r.view, r.frames, r.tolerance_px);
  if (!r.visibility_rule.empty()) {
    s += "Visibility: the " + r.visibility_rule + " rule (truth.json version " + std::to_string(r.truth_version) + ").";
    s += r.has_oracle ? " Oracle: the best labelling of the candidates in " + r.oracle_source +
                            " given the truth; loss = error rate - oracle rate.\n\n"
                      : "\n\n";
  }
  const bool o = r.has_oracle;
  s += std::string("| label | label errors | missed detections | error rate (%) |") + (o ? " oracle (%) | loss (%) |" : "") +
       " class-level rate (%) | median px |\n";
  s += std::string("| --- | ---: | ---: | ---: |") + (o ? " ---: | ---: |" : "") + " ---: | ---: |\n";
  for (size_t k = 0; k < kNumLabels; ++k) {
    const LabelScore& l = r.labels[k];
    s += "| " + std::string(kLabelNames[k]) + " | " + std::to_string(l.label_errors) + " | " +
         std::to_string(l.missed_detections) + " | " + Fixed(l.error_rate_percent) + " | " +
         (o ? Fixed(l.oracle_error_rate_percent) + " | " + Fixed(l.loss_percent) + " | " : "") +
         Fixed(l.class_error_rate_percent) + " | " + Fixed(l.median_distance_px) + " |\n";
  }
  s += "| **average** | " + std::to_string(r.label_errors) + " | " + std::to_string(r.missed_detections) + " | **" +
       Fixed(r.average_error_rate_percent) + "** | " +
       (o ? Fixed(r.average_oracle_error_rate_percent) + " | **" + Fixed(r.average_loss_percent) + "** | " : "") +
       Fixed(r.average_class_error_rate_percent) + " | " + Fixed(r.median_distance_px) + " |\n\n";
  s += "Average error rate: **" + Fixed(r.average_error_rate_percent) + " %** (class level " +
       Fixed(r.average_class_error_rate_percent) + " %)";
  if (o) {
    s += "; oracle " + Fixed(r.average_oracle_error_rate_percent) + " %, loss **" + Fixed(r.average_loss_percent) + " %**";
  }
  s += ".\nSwap events: " + std::to_string(r.swaps.hands) + " hands, " + std::to_string(r.swaps.feet) + " feet (" +
       Fixed(r.swaps.per_100_frames) + " per 100 frames).\n";
  for (const std::string& w : r.warnings) s += "\n> warning: " + w + "\n";
  return s;
}

std::string FormatMarkdown(const CandidateReport& r) {
  std::string s = Title("Candidate extraction", r.view, r.frames, r.tolerance_px);
  s += "| label | visible frames | detected | detected (%) |\n";
  s += "| --- | ---: | ---: | ---: |\n";
  for (size_t k = 0; k < kNumLabels; ++k) {
    const CandidateLabelScore& l = r.labels[k];
    s += "| " + std::string(kLabelNames[k]) + " | " + std::to_string(l.visible_frames) + " | " +
         std::to_string(l.detected) + " | " + Fixed(l.detected_percent) + " |\n";
  }
  s += "| **overall** | " + std::to_string(r.visible_total) + " | " + std::to_string(r.detected_total) + " | **" +
       Fixed(r.detected_percent) + "** |\n\n";
  s += std::to_string(r.candidates) + " candidates, " + Fixed(r.mean_candidates_per_frame) + " per frame; " +
       std::to_string(r.candidates_outside) + " (" + Fixed(r.outside_percent) + " %) in no region.\n";
  s += "Oracle labelling of these candidates (the floor of any labeller): average error rate **" +
       Fixed(r.oracle.average_error_rate_percent) + " %** (class level " + Fixed(r.oracle.average_class_error_rate_percent) +
       " %)" + (r.oracle.visibility_rule.empty() ? "" : ", " + r.oracle.visibility_rule + " rule") + ".\n";
  for (const std::string& w : r.oracle.warnings) s += "\n> warning: " + w + "\n";
  return s;
}

std::string FormatJson(const EvalReport& r) {
  ordered_json j;
  j["kind"] = "track";
  j["view"] = r.view;
  j["frames"] = r.frames;
  j["track_frames"] = r.track_frames;
  j["tolerance_px"] = r.tolerance_px;
  ordered_json labels = ordered_json::object();
  for (size_t k = 0; k < kNumLabels; ++k) {
    const LabelScore& l = r.labels[k];
    labels[std::string(kLabelNames[k])] = {
        {"scored", l.scored},
        {"frames", l.frames},
        {"visible_frames", l.visible_frames},
        {"label_errors", l.label_errors},
        {"missed_detections", l.missed_detections},
        {"error_rate_percent", Number(l.error_rate_percent)},
        {"class_label_errors", l.class_label_errors},
        {"class_missed_detections", l.class_missed_detections},
        {"class_error_rate_percent", Number(l.class_error_rate_percent)},
        {"distance_samples", l.distance_samples},
        {"median_distance_px", Number(l.median_distance_px)},
        {"oracle_error_rate_percent", Number(l.oracle_error_rate_percent)},
        {"oracle_class_error_rate_percent", Number(l.oracle_class_error_rate_percent)},
        {"loss_percent", Number(l.loss_percent)},
    };
  }
  j["labels"] = std::move(labels);
  j["average"] = {
      {"label_errors", r.label_errors},
      {"missed_detections", r.missed_detections},
      {"error_rate_percent", Number(r.average_error_rate_percent)},
      {"class_error_rate_percent", Number(r.average_class_error_rate_percent)},
      {"median_distance_px", Number(r.median_distance_px)},
      {"oracle_error_rate_percent", Number(r.average_oracle_error_rate_percent)},
      {"oracle_class_error_rate_percent", Number(r.average_oracle_class_error_rate_percent)},
      {"loss_percent", Number(r.average_loss_percent)},
  };
  j["swaps"] = {
      {"hands", r.swaps.hands_scored ? ordered_json(r.swaps.hands) : ordered_json(nullptr)},
      {"feet", r.swaps.feet_scored ? ordered_json(r.swaps.feet) : ordered_json(nullptr)},
      {"per_100_frames", r.swaps.per_100_frames},
  };
  j["oracle"] = r.has_oracle ? ordered_json{{"candidates", r.oracle_source}} : ordered_json(nullptr);
  j["truth"] = {{"version", r.truth_version}, {"visibility", r.visibility_rule}};
  j["warnings"] = r.warnings;
  return j.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

std::string FormatJson(const CandidateReport& r) {
  ordered_json j;
  j["kind"] = "candidates";
  j["view"] = r.view;
  j["frames"] = r.frames;
  j["tolerance_px"] = r.tolerance_px;
  ordered_json labels = ordered_json::object();
  for (size_t k = 0; k < kNumLabels; ++k) {
    const CandidateLabelScore& l = r.labels[k];
    labels[std::string(kLabelNames[k])] = {
        {"visible_frames", l.visible_frames},
        {"detected", l.detected},
        {"detected_percent", Number(l.detected_percent)},
    };
  }
  j["labels"] = std::move(labels);
  j["overall"] = {
      {"visible_frames", r.visible_total},
      {"detected", r.detected_total},
      {"detected_percent", Number(r.detected_percent)},
      {"candidates", r.candidates},
      {"candidates_outside", r.candidates_outside},
      {"outside_percent", Number(r.outside_percent)},
      {"mean_candidates_per_frame", r.mean_candidates_per_frame},
      {"oracle_error_rate_percent", Number(r.oracle.average_error_rate_percent)},
      {"oracle_class_error_rate_percent", Number(r.oracle.average_class_error_rate_percent)},
  };
  j["oracle"] = ordered_json::parse(FormatJson(r.oracle));
  return j.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace geomocap::eval
