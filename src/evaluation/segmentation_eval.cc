#include "geomocap/evaluation/segmentation_eval.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomocap/media/frame_source.h"
#include "geomocap/media/image_sequence.h"
#include "geomocap/segment/segmenter.h"
#include "geomocap/core/percentile.h"

namespace geomocap::pipeline {
namespace {

namespace fs = std::filesystem;

// The frame number of "mask_00012.png": the last run of digits of the stem; -1 when none.
int FrameNumber(const fs::path& file) {
  const std::string stem = file.stem().string();
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 9) return -1;
  return std::stoi(stem.substr(begin, end - begin));
}

void Finish(TipShare* t) { t->inside_percent = t->visible > 0 ? 100.0 * static_cast<double>(t->inside) / static_cast<double>(t->visible) : -1; }

std::string Percent(double v) {
  if (v < 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

bool InRange(double v) { return std::isfinite(v) && v >= 0 && v <= 100; }

}  // namespace

bool SegmentationEvalOptions::IsValid(std::string* error) const {
  if (!InRange(boundary_tolerance_px)) {
    if (error) *error = "boundary_tolerance_px must be in [0, 100]";
    return false;
  }
  if (!InRange(tip_tolerance_px)) {
    if (error) *error = "tip_tolerance_px must be in [0, 100]";
    return false;
  }
  return true;
}

bool TipInsideMask(const cv::Mat& mask, double x, double y, double tolerance_px) {
  assert(mask.type() == CV_8UC1);
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  const int x0 = std::max(0, static_cast<int>(std::ceil(x - tolerance_px)));
  const int x1 = std::min(mask.cols - 1, static_cast<int>(std::floor(x + tolerance_px)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(y - tolerance_px)));
  const int y1 = std::min(mask.rows - 1, static_cast<int>(std::floor(y + tolerance_px)));
  const double t2 = tolerance_px * tolerance_px;
  for (int py = y0; py <= y1; ++py) {
    const uint8_t* row = mask.ptr<uint8_t>(py);
    for (int px = x0; px <= x1; ++px) {
      if (row[px] == 0) continue;
      const double dx = px - x, dy = py - y;
      if (dx * dx + dy * dy <= t2) return true;
    }
  }
  return false;
}

SegmentationFrameScore ScoreSegmentationFrame(const cv::Mat& mask, const cv::Mat& perfect, const eval::TruthFrame& truth,
                                              const SegmentationEvalOptions& options) {
  assert(mask.type() == CV_8UC1 && perfect.type() == CV_8UC1 && mask.size() == perfect.size());
  SegmentationFrameScore s;
  s.frame = truth.frame;
  s.iou = segment::MaskIoU(mask, perfect);
  s.boundary_f = segment::BoundaryFScore(mask, perfect, options.boundary_tolerance_px);
  for (int k = 0; k < eval::kNumLabels; ++k) {
    const size_t l = static_cast<size_t>(k);
    s.visible[l] = truth.visible[l];
    s.inside[l] = truth.visible[l] && TipInsideMask(mask, truth.tips[l].x, truth.tips[l].y, options.tip_tolerance_px);
  }
  return s;
}

StatusOr<SegmentationReport> EvaluateSegmentation(const fs::path& view_dir, const std::string& masks,
                                                  const SegmentationEvalOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("segmentation eval: " + why);
  GEOMOCAP_ASSIGN_OR_RETURN(const eval::GroundTruth truth, eval::ReadTruthJson(view_dir));
  std::map<int, const eval::TruthFrame*> by_frame;
  for (const eval::TruthFrame& f : truth.frames) by_frame[f.frame] = &f;
  std::error_code ec;
  const fs::path perfect_dir = fs::is_directory(view_dir / "clean", ec) ? view_dir / "clean" : view_dir / "masks";
  GEOMOCAP_ASSIGN_OR_RETURN(std::vector<fs::path> files, media::ListImageFiles(masks));
  media::MaskSequence ours(files);
  SegmentationReport report;
  report.masks = masks;
  cv::Mat mask, perfect;
  std::vector<double> ious;
  double iou_sum = 0, bf_sum = 0;
  std::map<int, bool> scored;
  for (size_t i = 0; i < ours.size(); ++i) {
    const fs::path& file = ours.path(i);
    const int frame = FrameNumber(file);
    if (frame < 0) return DataError("mask '" + file.string() + "': no frame number in the file name (mask_NNNNN.png)");
    const auto it = by_frame.find(frame);
    if (it == by_frame.end()) {
      return DataError("mask '" + file.string() + "': frame " + std::to_string(frame) + " is not in " +
                       (view_dir / "truth.json").string());
    }
    GEOMOCAP_RETURN_IF_ERROR(ours.Read(i, &mask));
    const fs::path perfect_file = perfect_dir / file.filename();
    if (!fs::is_regular_file(perfect_file, ec)) {
      return NotFoundError("'" + perfect_file.string() + "': no perfect mask for '" + file.string() + "'");
    }
    media::MaskSequence one({perfect_file});
    GEOMOCAP_RETURN_IF_ERROR(one.Read(0, &perfect));
    if (perfect.size() != mask.size()) {
      return DataError("mask '" + file.string() + "': size " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                       " differs from '" + perfect_file.string() + "' (" + std::to_string(perfect.cols) + "x" +
                       std::to_string(perfect.rows) + ")");
    }
    const SegmentationFrameScore s = ScoreSegmentationFrame(mask, perfect, *it->second, options);
    ious.push_back(s.iou);
    iou_sum += s.iou;
    bf_sum += s.boundary_f;
    for (size_t l = 0; l < static_cast<size_t>(eval::kNumLabels); ++l) {
      report.labels[l].visible += s.visible[l] ? 1 : 0;
      report.labels[l].inside += s.inside[l] ? 1 : 0;
    }
    scored[frame] = true;
    report.per_frame.push_back(s);
  }
  report.frames = static_cast<int>(report.per_frame.size());
  if (report.frames == 0) return NotFoundError("'" + masks + "': no mask to score");
  const double n = report.frames;
  report.mean_iou = iou_sum / n;
  report.mean_boundary_f = bf_sum / n;
  report.min_iou = *std::min_element(ious.begin(), ious.end());
  report.p5_iou = Percentile(ious, 0.05);
  for (TipShare& t : report.labels) {
    report.tips.visible += t.visible;
    report.tips.inside += t.inside;
    Finish(&t);
  }
  Finish(&report.tips);
  const long missing = static_cast<long>(truth.frames.size()) - static_cast<long>(scored.size());
  if (missing > 0) {
    report.warnings.push_back(std::to_string(missing) + " frame(s) of " + (view_dir / "truth.json").string() +
                              " have no mask in '" + masks + "' and are not scored");
  }
  return report;
}

std::string FormatSegmentationMarkdown(const SegmentationReport& r, const SegmentationEvalOptions& options) {
  std::string md;
  char line[512];
  std::snprintf(line, sizeof line,
                "| masks | frames | tips inside %% (%.3g px) | mean IoU | p5 IoU | min IoU | mean boundary F (%.3g px) |\n"
                "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n| %s | %d | %s | %.3f | %.3f | %.3f | %.3f |\n\n",
                options.tip_tolerance_px, options.boundary_tolerance_px, r.masks.c_str(), r.frames,
                Percent(r.tips.inside_percent).c_str(), r.mean_iou, r.p5_iou, r.min_iou, r.mean_boundary_f);
  md += line;
  md += "| label | visible tips | inside | inside % |\n| --- | ---: | ---: | ---: |\n";
  for (int k = 0; k < eval::kNumLabels; ++k) {
    const TipShare& t = r.labels[static_cast<size_t>(k)];
    std::snprintf(line, sizeof line, "| %s | %ld | %ld | %s |\n", std::string(eval::kLabelNames[static_cast<size_t>(k)]).c_str(),
                  t.visible, t.inside, Percent(t.inside_percent).c_str());
    md += line;
  }
  std::snprintf(line, sizeof line, "| **all** | %ld | %ld | %s |\n", r.tips.visible, r.tips.inside, Percent(r.tips.inside_percent).c_str());
  md += line;
  return md;
}

std::string FormatSegmentationJson(const SegmentationReport& r, const SegmentationEvalOptions& options) {
  using nlohmann::json;
  auto percent = [](double v) { return v < 0 ? json(nullptr) : json(v); };
  auto share = [&](const TipShare& t) { return json{{"visible", t.visible}, {"inside", t.inside}, {"inside_percent", percent(t.inside_percent)}}; };
  json j;
  j["masks"] = r.masks;
  j["frames"] = r.frames;
  j["tip_tolerance_px"] = options.tip_tolerance_px;
  j["boundary_tolerance_px"] = options.boundary_tolerance_px;
  j["tips_inside_percent"] = percent(r.tips.inside_percent);
  j["mean_iou"] = r.mean_iou;
  j["p5_iou"] = r.p5_iou;
  j["min_iou"] = r.min_iou;
  j["mean_boundary_f"] = r.mean_boundary_f;
  j["tips"] = share(r.tips);
  json labels = json::object();
  for (int k = 0; k < eval::kNumLabels; ++k) labels[std::string(eval::kLabelNames[static_cast<size_t>(k)])] = share(r.labels[static_cast<size_t>(k)]);
  j["labels"] = labels;
  json frames = json::array();
  for (const SegmentationFrameScore& s : r.per_frame) {
    json tips = json::object();
    for (int k = 0; k < eval::kNumLabels; ++k) {
      const size_t l = static_cast<size_t>(k);
      tips[std::string(eval::kLabelNames[l])] = s.visible[l] ? json(s.inside[l]) : json(nullptr);
    }
    frames.push_back({{"frame", s.frame}, {"iou", s.iou}, {"boundary_f", s.boundary_f}, {"tips_inside", tips}});
  }
  j["per_frame"] = frames;
  j["warnings"] = r.warnings;
  return j.dump(2) + "\n";
}

bool PlateDifferenceOptions::IsValid(std::string* error) const {
  if (!(threshold > 0 && threshold < 255)) {
    if (error) *error = "threshold must be in (0, 255)";
    return false;
  }
  return true;
}

Status PlateDifferenceMask(const cv::Mat& bgr, const cv::Mat& plate, const PlateDifferenceOptions& options, cv::Mat* mask) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("plate difference: " + why);
  if (mask == nullptr) return InvalidArgumentError("plate difference: no output mask given");
  if (bgr.type() != CV_8UC3 || plate.type() != CV_8UC3 || bgr.size() != plate.size()) {
    return InvalidArgumentError("plate difference: frame and plate must be CV_8UC3 of one size");
  }
  mask->create(bgr.size(), CV_8UC1);
  const int t = static_cast<int>(std::floor(options.threshold));  // a difference d is person when d > threshold
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* f = bgr.ptr<uint8_t>(y);
    const uint8_t* p = plate.ptr<uint8_t>(y);
    uint8_t* m = mask->ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(f[3 * x + k] - p[3 * x + k]));
      m[x] = d > t ? 255 : 0;
    }
  }
  static const cv::Mat kSquare = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::morphologyEx(*mask, *mask, cv::MORPH_OPEN, kSquare);
  return Status::Ok();
}

StatusOr<fs::path> ViewVideo(const fs::path& view_dir) {
  std::error_code ec;
  for (const char* name : {"video.avi", "video.mp4", "video.mkv"}) {
    if (fs::is_regular_file(view_dir / name, ec)) return view_dir / name;
  }
  return NotFoundError("'" + view_dir.string() + "': no video.avi, video.mp4 or video.mkv (render with --video)");
}

StatusOr<int> WritePlateDifferenceMasks(const fs::path& view_dir, const fs::path& out_dir, const PlateDifferenceOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("plate difference: " + why);
  GEOMOCAP_ASSIGN_OR_RETURN(const fs::path video, ViewVideo(view_dir));
  const fs::path plate_file = view_dir / "background.png";
  const cv::Mat plate = cv::imread(plate_file.string(), cv::IMREAD_COLOR);
  if (plate.empty()) return NotFoundError("'" + plate_file.string() + "': no readable background plate");
  GEOMOCAP_ASSIGN_OR_RETURN(std::unique_ptr<media::FrameSource> source, media::FrameSource::Open(video.string()));
  if (source->info().size != plate.size()) {
    return DataError("'" + plate_file.string() + "': size differs from the video '" + video.string() + "'");
  }
  std::error_code ec;
  const bool created = !fs::exists(out_dir, ec);
  fs::create_directories(out_dir, ec);
  if (ec) return IoError("cannot create '" + out_dir.string() + "': " + ec.message());
  std::vector<fs::path> written;
  auto undo = [&](const Status& s) {
    for (const fs::path& p : written) fs::remove(p, ec);
    if (created) fs::remove(out_dir, ec);
    return s;
  };
  cv::Mat frame, mask;
  int index = 0;
  for (;;) {
    auto more = source->Next(&frame, &index);
    if (!more.ok()) return undo(more.status());
    if (!*more) break;
    if (Status s = PlateDifferenceMask(frame, plate, options, &mask); !s.ok()) return undo(s);
    char name[64];
    std::snprintf(name, sizeof name, "mask_%05d.png", index);
    if (Status s = media::WriteImageAtomically(out_dir / name, mask); !s.ok()) return undo(s);
    written.push_back(out_dir / name);
  }
  if (written.empty()) return undo(DataError("'" + video.string() + "': no frame"));
  return static_cast<int>(written.size());
}

}  // namespace geomocap::pipeline
