// Tiny hand-made ground truth for the eval tests: a 40x30 image with one rectangle per label
// region, written as a view folder (truth.json + regions/regions_NNNNN.png) exactly as
// docs/GROUND_TRUTH.md lays it out. Header-only so that the CLI test shares it.
#pragma once

#include <array>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomocap/eval/ground_truth.h"
#include "geomocap/eval/track_csv.h"

namespace geomocap::eval::test {

inline constexpr int kWidth = 40;
inline constexpr int kHeight = 30;

// Region rectangles (x, y, w, h), kLabelNames order. The subject faces the camera, so the left
// hand is on the image's right.
inline const std::array<cv::Rect, kNumLabels> kRects = {
    cv::Rect(15, 0, 10, 6),  // head
    cv::Rect(32, 8, 6, 6),   // left_hand
    cv::Rect(2, 8, 6, 6),    // right_hand
    cv::Rect(24, 24, 6, 6),  // left_foot
    cv::Rect(10, 24, 6, 6),  // right_foot
};

// A point well inside each region (also the tip in the standard truth).
inline ImagePoint Centre(int label) {
  const cv::Rect& r = kRects[static_cast<size_t>(label)];
  return ImagePoint{static_cast<float>(r.x + r.width / 2), static_cast<float>(r.y + r.height / 2)};
}

inline cv::Mat StandardRegionsMat() {
  cv::Mat m = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int k = 0; k < kNumLabels; ++k) {
    cv::Mat roi = m(kRects[static_cast<size_t>(k)]);
    roi |= cv::Scalar(1 << k);
  }
  return m;
}

inline RegionMask ToRegionMask(const cv::Mat& m) {
  RegionMask r;
  r.width = m.cols;
  r.height = m.rows;
  r.bits.assign(m.datastart, m.dataend);
  return r;
}

inline RegionMask StandardRegions() { return ToRegionMask(StandardRegionsMat()); }

// Every extremity visible, tips at the region centres.
inline TruthFrame StandardTruth(int frame) {
  TruthFrame t;
  t.frame = frame;
  for (int k = 0; k < kNumLabels; ++k) {
    t.tips[static_cast<size_t>(k)] = Centre(k);
    t.visible[static_cast<size_t>(k)] = true;
  }
  return t;
}

inline TrackFrame EmptyTrackFrame(int frame) {
  TrackFrame f;
  f.frame = frame;
  return f;
}

inline void Place(TrackFrame* f, int label, ImagePoint p) {
  f->present[static_cast<size_t>(label)] = true;
  f->position[static_cast<size_t>(label)] = p;
}

// truth.json as `geomocap synth` writes it: version 2 (the protrusion rule, with the overlap
// rule beside it: a visible extremity is overlap-visible too) or version 1 (no such fields).
inline nlohmann::json TruthJson(const std::vector<TruthFrame>& frames, int version = 2) {
  nlohmann::json j;
  j["version"] = version;
  if (version >= 2) j["visibility"] = {{"rule", "protrusion"}, {"margin", 0.03}};
  j["view"] = "front";
  j["image_size"] = {kWidth, kHeight};
  j["frame_rate_hz"] = 30.0;
  j["labels"] = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
  j["joint_names"] = {"hips"};
  j["role_names"] = {"hips", "head_top"};
  j["frames"] = nlohmann::json::array();
  for (const TruthFrame& f : frames) {
    nlohmann::json jf;
    jf["frame"] = f.frame;
    jf["silhouette_area"] = 300;
    for (size_t k = 0; k < kNumLabels; ++k) {
      const std::string name(kLabelNames[k]);
      jf["tips"][name] = {f.tips[k].x, f.tips[k].y};
      jf["visible"][name] = f.visible[k];
      if (version >= 2) {
        jf["visible_overlap"][name] = f.visible[k] || f.visible_overlap[k];
        jf["clearance_px"][name] = f.visible[k] ? 10.0 : 0.0;
      }
    }
    if (version >= 2) jf["body_height_px"] = 30.0;
    jf["joints_2d"] = {{20.0, 15.0}};
    jf["joints_3d"] = {{0.0, 0.95, 0.01}};
    jf["roles_3d"] = {{0.0, 0.93, 0.0}, {0.01, 1.75, 0.02}};
    j["frames"].push_back(jf);
  }
  return j;
}

// Writes a view folder: truth.json and one standard region PNG per frame.
inline void WriteView(const std::filesystem::path& dir, const std::vector<TruthFrame>& frames) {
  std::filesystem::create_directories(dir / "regions");
  std::ofstream(dir / "truth.json") << TruthJson(frames).dump(2);
  const cv::Mat regions = StandardRegionsMat();
  for (const TruthFrame& f : frames) cv::imwrite(RegionMaskPath(dir, f.frame).string(), regions);
}

// The scenario with known counts, four frames (see metric_test.cc for the tally):
//   0: every label on its region centre, all visible                    -> all correct
//   1: head 10 px below its region; left hand absent but visible;
//      right foot absent and hidden                                     -> head LE, left_hand MD
//   2: hands swapped                                                    -> 2 LE, no class error
//   3: no track rows; head hidden, the other four visible               -> 4 MD
inline std::vector<TruthFrame> ScenarioTruth() {
  std::vector<TruthFrame> t = {StandardTruth(0), StandardTruth(1), StandardTruth(2), StandardTruth(3)};
  t[1].visible[kRightFoot] = false;
  t[3].visible[kHead] = false;
  return t;
}

inline std::string ScenarioTrackCsv() {
  return "frame,label,x,y,intensity\n"
         "0,head,20,3,50\n"
         "0,left_hand,35,11,30\n"
         "0,right_hand,5,11,30\n"
         "0,left_foot,27,27,40\n"
         "0,right_foot,13,27,40\n"
         "1,head,20,15,50\n"
         "1,right_hand,5,11,30\n"
         "1,left_foot,27,27,40\n"
         "2,head,20,3,50\n"
         "2,left_hand,5,11,30\n"
         "2,right_hand,35,11,30\n"
         "2,left_foot,27,27,40\n"
         "2,right_foot,13,27,40\n";
}

}  // namespace geomocap::eval::test
