#include "geomocap/evaluation/batch_tables.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <utility>

namespace geomocap::pipeline {
namespace {

std::string Percent(double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

// The mean rows under a table: per group (clean views, noisy views, all), the mean of each
// numeric column over the views that have it (NaN cells, such as a profile's unlabelled feet,
// are left out). `lead` holds the cells before the numbers (sequence, view, ...); `format` of
// column k prints it; frames are summed.
struct MeanInput {
  bool noisy = false;
  int frames = 0;
  std::vector<double> values;
};
std::string MeanRows(const std::vector<MeanInput>& rows, int lead_cells,
                     const std::function<std::string(size_t column, double value)>& format) {
  std::string md;
  for (const int group : {0, 1, 2}) {  // clean, noisy, all
    std::vector<double> sum;
    std::vector<int> count;
    int views = 0, frames = 0;
    for (const MeanInput& r : rows) {
      if ((group == 0 && r.noisy) || (group == 1 && !r.noisy)) continue;
      ++views;
      frames += r.frames;
      sum.resize(r.values.size(), 0);
      count.resize(r.values.size(), 0);
      for (size_t k = 0; k < r.values.size(); ++k) {
        if (std::isnan(r.values[k])) continue;
        sum[k] += r.values[k];
        ++count[k];
      }
    }
    if (views == 0) continue;
    md += std::string("| **mean, ") + (group == 0 ? "clean" : group == 1 ? "noisy" : "all") + " (" + std::to_string(views) +
          " views)** |";
    for (int c = 1; c < lead_cells; ++c) md += " |";
    md += " " + std::to_string(frames) + " |";
    for (size_t k = 0; k < sum.size(); ++k) {
      md += " " + (count[k] > 0 ? format(k, sum[k] / count[k]) : std::string("-")) + " |";
    }
    md += "\n";
  }
  return md;
}

// The per-view columns every labelling table shares, after the five label rates: average,
// oracle, loss, swaps per 100 frames, class average.
std::string LabellerCells(const eval::EvalReport& r) {
  char b[160];
  std::snprintf(b, sizeof b, "%s | %s | %s | %.1f | %s", Percent(r.average_error_rate_percent).c_str(),
                Percent(r.average_oracle_error_rate_percent).c_str(), Percent(r.average_loss_percent).c_str(),
                r.swaps.per_100_frames, Percent(r.average_class_error_rate_percent).c_str());
  return b;
}
std::vector<double> LabellerValues(const eval::EvalReport& r) {
  std::vector<double> v;
  for (const auto& l : r.labels) v.push_back(l.error_rate_percent);
  v.insert(v.end(), {r.average_error_rate_percent, r.average_oracle_error_rate_percent, r.average_loss_percent,
                     r.swaps.per_100_frames, r.average_class_error_rate_percent});
  return v;
}
constexpr const char* kLabellerHeader =
    "head | left hand | right hand | left foot | right foot | average | oracle | loss | swaps / 100 frames | class average";
constexpr const char* kLabellerRule = "---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---:";
constexpr const char* kLabellerNote =
    "oracle = the error rate of the best labelling of the same candidates given the truth (eval/oracle.h), "
    "the floor of any labeller on them; loss = average - oracle, what the labeller itself loses; swaps = "
    "left/right exchanges relative to the truth per 100 frames.";

}  // namespace

std::string ExtractionSummaryMarkdown(const std::vector<ExtractionTableRow>& rows, const BatchTableSettings& settings) {
  std::string md;
  char line[512];
  std::snprintf(line, sizeof line,
                "Extraction (%s mode, H = %.3g x silhouette height, region tolerance %.3g px): share of "
                "visible extremities reached by a candidate inside their region, %%; oracle: the error rate %% of "
                "the best labelling of these candidates given the truth (the floor of any labeller).\n\n",
                settings.mode == features::ExtractionMode::kIntra ? "intra" : "candidates", static_cast<double>(settings.h_fraction), settings.tolerance_px);
  md += line;
  md += "| sequence | view | frames | head | left hand | right hand | left foot | right foot | all | candidates outside regions % | candidates / frame | oracle error % | ms / frame |\n";
  md += "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  std::vector<MeanInput> means;
  for (const ExtractionTableRow& r : rows) {
    std::snprintf(line, sizeof line, "| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %.2f | %s | %.3f |\n",
                  r.sequence.c_str(), r.view.c_str(), r.report.frames, Percent(r.report.labels[0].detected_percent).c_str(),
                  Percent(r.report.labels[1].detected_percent).c_str(), Percent(r.report.labels[2].detected_percent).c_str(),
                  Percent(r.report.labels[3].detected_percent).c_str(), Percent(r.report.labels[4].detected_percent).c_str(),
                  Percent(r.report.detected_percent).c_str(), Percent(r.report.outside_percent).c_str(),
                  r.report.mean_candidates_per_frame, Percent(r.report.oracle.average_error_rate_percent).c_str(), r.ms_per_frame);
    md += line;
    MeanInput m{r.noisy, r.report.frames, {}};
    for (const auto& l : r.report.labels) m.values.push_back(l.detected_percent);
    m.values.insert(m.values.end(), {r.report.detected_percent, r.report.outside_percent, r.report.mean_candidates_per_frame,
                                     r.report.oracle.average_error_rate_percent, r.ms_per_frame});
    means.push_back(std::move(m));
  }
  md += MeanRows(means, 2, [](size_t k, double v) {
    char b[32];
    std::snprintf(b, sizeof b, k == 7 ? "%.2f" : k == 9 ? "%.3f" : "%.1f", v);
    return std::string(b);
  });
  return md;
}


std::string IntraSummaryMarkdown(const std::vector<IntraTableRow>& rows, const BatchTableSettings& settings) {
  std::string md;
  char line[640];
  std::snprintf(line, sizeof line,
                "Intra-image labelling (thesis 2.4; H = %.3g x silhouette height, adaptive; region tolerance %.3g px): "
                "error rate %% = (label errors + missed detections) / frames; ",
                static_cast<double>(settings.h_fraction), settings.tolerance_px);
  md += line;
  md += std::string(kLabellerNote) + "\n\n";
  md += std::string("| sequence | view | frames | ") + kLabellerHeader + " | mean RC | extraction ms | skeleton ms |\n";
  md += std::string("| --- | --- | ---: | ") + kLabellerRule + " | ---: | ---: | ---: |\n";
  std::vector<MeanInput> means;
  for (const IntraTableRow& r : rows) {
    const auto& l = r.report.labels;
    std::snprintf(line, sizeof line, "| %s | %s | %d | %s | %s | %s | %s | %s | %s | %.2f | %.3f | %.3f |\n",
                  r.sequence.c_str(), r.view.c_str(), r.report.frames, Percent(l[0].error_rate_percent).c_str(),
                  Percent(l[1].error_rate_percent).c_str(), Percent(l[2].error_rate_percent).c_str(),
                  Percent(l[3].error_rate_percent).c_str(), Percent(l[4].error_rate_percent).c_str(),
                  LabellerCells(r.report).c_str(), r.mean_reliability, r.extraction_ms, r.skeleton_ms);
    md += line;
    MeanInput m{r.noisy, r.report.frames, LabellerValues(r.report)};
    m.values.insert(m.values.end(), {r.mean_reliability, r.extraction_ms, r.skeleton_ms});
    means.push_back(std::move(m));
  }
  md += MeanRows(means, 2, [](size_t k, double v) {
    char b[32];
    std::snprintf(b, sizeof b, k == 10 ? "%.2f" : k > 10 ? "%.3f" : "%.1f", v);
    return std::string(b);
  });
  return md;
}


std::string TrackSummaryMarkdown(const std::vector<TrackTableRow>& rows, const BatchTableSettings& settings) {
  std::string md;
  char line[720];
  if (!settings.sequence) {
    std::snprintf(line, sizeof line,
                  "Bayesian tracking, frame by frame (thesis 3; H = %.3g x silhouette height, every maximum; region tolerance "
                  "%.3g px; hold %d frames, joined feet %s, swap repair %s, One Euro %s): error rate %% = (label errors + "
                  "missed detections) / frames; '-' = not labelled by the profile; ",
                  static_cast<double>(settings.h_fraction), settings.tolerance_px, settings.hold_frames, settings.joined_feet ? "on" : "off",
                  settings.swap_repair ? "on" : "off", settings.smooth ? "on" : "off");
  } else {
    std::snprintf(line, sizeof line,
                  "Sequence labelling (label/sequence.h: tracklets, min-cost paths on the thesis 3 prior maps, sides "
                  "per path; H = %.3g x silhouette height, every maximum; region tolerance %.3g px; joined feet %s): "
                  "error rate %% = (label errors + missed detections) / frames; '-' = not labelled by the profile; ",
                  static_cast<double>(settings.h_fraction), settings.tolerance_px, settings.joined_feet ? "on" : "off");
  }
  md += line;
  md += std::string(kLabellerNote) + "\n\n";
  md += std::string("| sequence | view | profile | frames | ") + kLabellerHeader + " | extraction ms | measures ms | tracker ms |\n";
  md += std::string("| --- | --- | --- | ---: | ") + kLabellerRule + " | ---: | ---: | ---: |\n";
  std::vector<MeanInput> means;
  for (const TrackTableRow& r : rows) {
    const auto& l = r.report.labels;
    std::snprintf(line, sizeof line, "| %s | %s | %s | %d | %s | %s | %s | %s | %s | %s | %.3f | %.3f | %.4f |\n",
                  r.sequence.c_str(), r.view.c_str(), r.profile.c_str(), r.report.frames,
                  Percent(l[0].error_rate_percent).c_str(), Percent(l[1].error_rate_percent).c_str(),
                  Percent(l[2].error_rate_percent).c_str(), Percent(l[3].error_rate_percent).c_str(),
                  Percent(l[4].error_rate_percent).c_str(), LabellerCells(r.report).c_str(), r.timing.extraction_ms_per_frame,
                  r.timing.measure_ms_per_frame, r.timing.tracker_ms_per_frame);
    md += line;
    MeanInput m{r.noisy, r.report.frames, LabellerValues(r.report)};
    m.values.insert(m.values.end(), {r.timing.extraction_ms_per_frame, r.timing.measure_ms_per_frame, r.timing.tracker_ms_per_frame});
    means.push_back(std::move(m));
  }
  md += MeanRows(means, 3, [](size_t k, double v) {
    char b[32];
    std::snprintf(b, sizeof b, k >= 12 ? "%.4f" : k >= 10 ? "%.3f" : "%.1f", v);
    return std::string(b);
  });
  return md;
}

}  // namespace geomocap::pipeline
