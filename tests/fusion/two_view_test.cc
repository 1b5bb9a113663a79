// Two-view fusion (thesis 4.1) on constructed views: triangulation with different scales per
// view, the one-view depth from the other view's section, label conflicts settled by the
// reliability coefficient, and the 3D tracker on swaps, dropouts, jumps and key frames.
#include "geomocap/fusion/two_view.h"

#include <gtest/gtest.h>

namespace geomocap::fusion {
namespace {

// Orthographic views of points given in subject heights (Y up from the soles): the front image
// shows X to the right, the side image (camera on +X) shows -Z to the right. Each view has its
// own scale (px per height) and placement.
struct Camera {
  double scale, centre_x, bottom_y;
};
ViewFrame View(const std::vector<std::pair<int, Eigen::Vector3d>>& points, const Camera& cam, bool side, double rc = 10) {
  ViewFrame v;
  v.has_silhouette = true;
  v.bottom_y = static_cast<float>(cam.bottom_y);
  v.top_y = static_cast<float>(cam.bottom_y - cam.scale);
  v.centre_x = static_cast<float>(cam.centre_x);
  v.reliability = rc;
  for (const auto& [label, p] : points) {
    const double u = side ? -p.z() : p.x();
    v.points.push_back({label, ImagePoint{static_cast<float>(cam.centre_x + u * cam.scale), static_cast<float>(cam.bottom_y - p.y() * cam.scale)}});
  }
  return v;
}

const std::vector<std::pair<int, Eigen::Vector3d>> kBody = {{0, {0.0, 1.0, 0.02}},
                                                           {1, {0.35, 0.55, 0.1}},
                                                           {2, {-0.3, 0.75, -0.15}},
                                                           {3, {0.1, 0.0, 0.05}},
                                                           {4, {-0.12, 0.08, -0.2}}};

TEST(FuseViews, TriangulatesViewsOfDifferentScales) {
  const ViewFrame front = View(kBody, {200, 160, 230}, false), side = View(kBody, {150, 90, 200}, true);
  const std::vector<Point3d> fused = FuseViews(front, side);
  ASSERT_EQ(fused.size(), 5u);
  for (const Point3d& p : fused) {
    EXPECT_EQ(p.source, Source::kBothViews);
    EXPECT_FALSE(p.relabelled);
    EXPECT_LT((p.position - kBody[static_cast<size_t>(p.label)].second).norm(), 1e-5) << "label " << p.label;
  }
}

TEST(FuseViews, AFixedStandingHeightKeepsTheScaleWhenTheSilhouetteGrows) {
  // Arms raised above the head: the silhouette is 20 % taller than the standing height. With
  // the standing height as the scale, every point keeps its true coordinates; with the
  // frame's own height, all shrink by 1 / 1.2.
  const Camera f{200, 160, 230}, s{150, 90, 200};
  ViewFrame front = View(kBody, f, false), side = View(kBody, s, true);
  front.top_y = static_cast<float>(f.bottom_y - 1.2 * f.scale), side.top_y = static_cast<float>(s.bottom_y - 1.2 * s.scale);
  const std::vector<Point3d> per_frame = FuseViews(front, side);
  front.height_px = static_cast<float>(f.scale), side.height_px = static_cast<float>(s.scale);
  const std::vector<Point3d> fixed = FuseViews(front, side);
  ASSERT_EQ(fixed.size(), 5u);
  ASSERT_EQ(per_frame.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    const Eigen::Vector3d& truth = kBody[static_cast<size_t>(fixed[i].label)].second;
    EXPECT_LT((fixed[i].position - truth).norm(), 1e-5);
    EXPECT_LT((per_frame[i].position - truth / 1.2).norm(), 1e-5);
  }
  // The centre of gravity: X = Z = 0, its height the views' mean.
  front.centre_y = static_cast<float>(f.bottom_y - 0.55 * f.scale), side.centre_y = static_cast<float>(s.bottom_y - 0.57 * s.scale);
  const auto centre = FuseCentre(front, side);
  ASSERT_TRUE(centre.has_value());
  EXPECT_LT((*centre - Eigen::Vector3d(0, 0.56, 0)).norm(), 1e-5);
  EXPECT_NEAR(FuseCentre(front, ViewFrame{})->y(), 0.55, 1e-5);  // one camera
  EXPECT_FALSE(FuseCentre(ViewFrame{}, side).has_value());
}

TEST(FuseViews, OneViewDepthComesFromTheOtherViewsSection) {
  // The right hand in front of the chest: seen from the front only. The side silhouette's
  // section at its height spans image x 80..120 (centre 90): depth -(100 - 90) / 150.
  auto body = kBody;
  ViewFrame front = View(body, {200, 160, 230}, false);
  body.erase(body.begin() + 2);
  ViewFrame side = View(body, {150, 90, 200}, true);
  side.sections.assign(151, {80.f, 120.f});
  const std::vector<Point3d> fused = FuseViews(front, side);
  ASSERT_EQ(fused.size(), 5u);
  const auto it = std::find_if(fused.begin(), fused.end(), [](const Point3d& p) { return p.label == 2; });
  ASSERT_NE(it, fused.end());
  EXPECT_EQ(it->source, Source::kFrontOnly);
  EXPECT_NEAR(it->position.x(), -0.3, 1e-5);
  EXPECT_NEAR(it->position.y(), 0.75, 1e-5);
  EXPECT_NEAR(it->position.z(), -(100.0 - 90.0) / 150.0, 1e-5);
  // Without sections: the silhouette's centre.
  side.sections.clear();
  const auto again = FuseViews(front, side);
  const auto h = std::find_if(again.begin(), again.end(), [](const Point3d& p) { return p.label == 2; });
  EXPECT_NEAR(h->position.z(), 0, 1e-9);
}

TEST(FuseViews, TheMoreReliableViewsLabelWinsAConflict) {
  // The side view calls the left hand "head" (it hides the head; thesis Fig. 4.3).
  auto side_points = kBody;
  side_points.erase(side_points.begin());  // the real head hidden in the side view
  side_points[0].first = 0;                // the left hand labelled head
  for (double side_rc : {6.0, 10.0}) {
    ViewFrame front = View(kBody, {200, 160, 230}, false, side_rc < 10 ? 10 : 7);
    ViewFrame side = View(side_points, {150, 90, 200}, true, side_rc);
    const std::vector<Point3d> fused = FuseViews(front, side);
    // The front's left hand (0.55 high) and the side's "head" at the same height are one point.
    const auto at_hand_height = std::find_if(fused.begin(), fused.end(), [](const Point3d& p) {
      return std::abs(p.position.y() - 0.55) < 1e-6 && p.source == Source::kBothViews;
    });
    ASSERT_NE(at_hand_height, fused.end()) << side_rc;
    EXPECT_TRUE(at_hand_height->relabelled);
    EXPECT_EQ(at_hand_height->label, side_rc < 10 ? 1 : 0) << "RC front " << front.reliability << ", side " << side_rc;
    int labels_seen[5] = {};
    for (const Point3d& p : fused) ++labels_seen[p.label];
    for (int k = 0; k < 5; ++k) EXPECT_LE(labels_seen[k], 1) << "label " << k << " twice";
  }
}

std::vector<Point3d> Points(const std::vector<std::pair<int, Eigen::Vector3d>>& body) {
  std::vector<Point3d> out;
  for (const auto& [l, p] : body) out.push_back({l, p, Source::kBothViews, false, {}});
  return out;
}

TEST(Tracker3d, KeepsLabelsThroughASwapHoldsDropoutsAndRejectsJumps) {
  Tracker3d tracker;
  TrackedFrame3d out;
  tracker.Step(Points(kBody), true, &out);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(out.points[static_cast<size_t>(k)]);
  // A left hand / left foot inversion from the views (thesis Fig. 4.4): the tracker restores it.
  auto swapped = kBody;
  std::swap(swapped[1].first, swapped[3].first);
  tracker.Step(Points(swapped), false, &out);
  EXPECT_LT((out.points[1]->position - kBody[1].second).norm(), 1e-9);
  EXPECT_LT((out.points[3]->position - kBody[3].second).norm(), 1e-9);
  EXPECT_TRUE(out.points[1]->relabelled);
  // The right foot lost in both views: held at its last position for 5 frames, then gone.
  auto lost = kBody;
  lost.erase(lost.begin() + 4);
  for (int frame = 1; frame <= 7; ++frame) {
    tracker.Step(Points(lost), false, &out);
    if (frame <= 5) {
      ASSERT_TRUE(out.points[4]) << frame;
      EXPECT_EQ(out.points[4]->source, Source::kHeld);
      EXPECT_LT((out.points[4]->position - kBody[4].second).norm(), 1e-12);
    } else {
      EXPECT_FALSE(out.points[4]) << frame;
    }
  }
  // A jump of the head beyond max_jump is no match: the head is held, not moved.
  auto jumped = lost;
  jumped[0].second += Eigen::Vector3d(0.5, 0, 0);
  tracker.Step(Points(jumped), false, &out);
  ASSERT_TRUE(out.points[0]);
  EXPECT_EQ(out.points[0]->source, Source::kHeld);
  EXPECT_LT((out.points[0]->position - kBody[0].second).norm(), 1e-12);
  // A key frame takes the views' labels as they are.
  tracker.Step(Points(jumped), true, &out);
  EXPECT_TRUE(out.key_frame);
  EXPECT_LT((out.points[0]->position - jumped[0].second).norm(), 1e-12);
  EXPECT_EQ(out.points[0]->source, Source::kBothViews);
}

TEST(Tracker3d, KeyFramesNeedEveryPointInBothViewsAtFullReliability) {
  const ViewFrame front = View(kBody, {200, 160, 230}, false), side = View(kBody, {150, 90, 200}, true);
  EXPECT_TRUE(IsKeyFrame(front, side, FuseViews(front, side)));
  ViewFrame doubtful = side;
  doubtful.reliability = 9;
  EXPECT_FALSE(IsKeyFrame(front, doubtful, FuseViews(front, doubtful)));
  ViewFrame partial = side;
  partial.points.pop_back();
  EXPECT_FALSE(IsKeyFrame(front, partial, FuseViews(front, partial)));
}

}  // namespace
}  // namespace geomocap::fusion
