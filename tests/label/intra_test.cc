// The intra-image classification (thesis 2.4.3) on plain numbers: the worked example of
// Fig. 2.19, Table 2.2, the configurations of Fig. 2.18, left/right, reliability, bad input.
#include "geomocap/label/intra.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace geomocap::label {
namespace {

constexpr float kPi = 3.14159265f;
constexpr float kUpright = kPi / 2;  // a vertical torso axis (mod pi)

// Distances are the straight lines between the points (what a straight-limbed figure's
// skeleton gives); from_cog the straight line from the CoG.
IntraFeatures Make(std::vector<ImagePoint> pts, ImagePoint cog, float bottom) {
  IntraFeatures f;
  f.frame = 3;
  f.centre_of_gravity = cog;
  f.silhouette_bottom = bottom;
  f.silhouette_height = bottom;
  f.torso_valid = true;
  f.torso_angle = kUpright;
  const size_t n = pts.size();
  for (size_t i = 0; i < n; ++i) f.points.push_back(Candidate{pts[i], 10.f + static_cast<float>(i), static_cast<int>(i)});
  f.geodesic.assign(n * n, 0);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) f.geodesic[i * n + j] = std::hypot(pts[i].x - pts[j].x, pts[i].y - pts[j].y);
    f.from_cog.push_back(std::hypot(pts[i].x - cog.x, pts[i].y - cog.y));
  }
  return f;
}

void ExpectAt(const LabelledFrame& f, Extremity e, ImagePoint p) {
  const LabelledPoint& l = f.labels[static_cast<size_t>(e)];
  ASSERT_TRUE(l.present) << kExtremityNames[static_cast<size_t>(e)];
  EXPECT_FLOAT_EQ(l.position.x, p.x) << kExtremityNames[static_cast<size_t>(e)];
  EXPECT_FLOAT_EQ(l.position.y, p.y) << kExtremityNames[static_cast<size_t>(e)];
}

TEST(HandTests, WorkedExampleOfFigure219IsAHand) {
  // l1 = 223, l2 = 318, dy = 135, CoG_down = 221; C lies below the CoG.
  HandTestInput in;
  in.l1 = 223;
  in.l2 = 318;
  in.dy = 135;
  in.cog_down = 221;
  in.cog_y = 200;
  in.c_y = 286;  // foot at 421 = CoG + CoG_down; C = foot - dy
  const HandTestResult r = RunHandTests(in);
  EXPECT_TRUE(r.farther_than_leg);  // 318 > 223 + 74.3
  EXPECT_TRUE(r.high_above_foot);   // 135 > 110.5
  EXPECT_FALSE(r.above_cog);        // below the CoG
  EXPECT_EQ(r.affirmative, 2);
  EXPECT_TRUE(r.hand);
}

TEST(HandTests, ThresholdsAreStrict) {
  HandTestInput in;
  in.l1 = 300;
  in.l2 = 400;  // exactly l1 + l1/3: not farther
  in.dy = 50;
  in.cog_down = 100;  // exactly half: not higher
  in.c_y = 10;
  in.cog_y = 10;      // same row: not above
  const HandTestResult r = RunHandTests(in);
  EXPECT_EQ(r.affirmative, 0);
  EXPECT_FALSE(r.hand);
}

TEST(LabelIntra, Table22ScoresPickTheFeet) {
  // The thesis's classification table: scores 160, 212, 208, 279, 287 -> CP4 and CP5 are the feet.
  IntraFeatures f = Make({{160, 20}, {100, 60}, {220, 60}, {190, 230}, {130, 230}}, {160, 120}, 230);
  const float table[5][5] = {{0, 21, 25, 54, 60}, {21, 0, 31, 82, 78}, {25, 31, 0, 73, 79},
                             {54, 82, 73, 0, 70}, {60, 78, 79, 70, 0}};
  for (size_t i = 0; i < 5; ++i) {
    for (size_t j = 0; j < 5; ++j) f.geodesic[i * 5 + j] = table[i][j];
  }
  LabelledFrame out;
  LabelIntra(f, IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kHeadHandHandFootFoot);
  ExpectAt(out, Extremity::kHead, {160, 20});
  // Subject faces the camera: their right hand is on the image's left.
  ExpectAt(out, Extremity::kRightHand, {100, 60});
  ExpectAt(out, Extremity::kLeftHand, {220, 60});
  ExpectAt(out, Extremity::kLeftFoot, {190, 230});
  ExpectAt(out, Extremity::kRightFoot, {130, 230});
  EXPECT_EQ(out.reliability, 10);
  EXPECT_EQ(out.frame, 3);
}

TEST(LabelIntra, FiveVerifiedWhenLowHandsOutscoreAFoot) {
  // Seated-like: legs foreshortened (feet close to the CoG), arms hanging low; a low hand's
  // score beats the left foot's. The verification swaps it back.
  IntraFeatures f = Make({{160, 20}, {110, 160}, {210, 160}, {185, 200}, {135, 200}}, {160, 140}, 200);
  const size_t n = 5;
  // Hand-foot paths go through the shoulders and the hips: long.
  auto set = [&](size_t i, size_t j, float d) { f.geodesic[i * n + j] = f.geodesic[j * n + i] = d; };
  set(0, 1, 170); set(0, 2, 170); set(1, 2, 220); set(0, 3, 190); set(0, 4, 190);
  set(1, 3, 300); set(1, 4, 300); set(2, 3, 300); set(2, 4, 300); set(3, 4, 80);
  f.from_cog = {120, 190, 190, 70, 70};
  LabelledFrame out;
  LabelIntra(f, IntraOptions{}, &out);
  ExpectAt(out, Extremity::kHead, {160, 20});
  ExpectAt(out, Extremity::kRightHand, {110, 160});
  ExpectAt(out, Extremity::kLeftHand, {210, 160});
  ExpectAt(out, Extremity::kLeftFoot, {185, 200});
  ExpectAt(out, Extremity::kRightFoot, {135, 200});
  IntraOptions table_only;
  table_only.verify_feet = false;
  LabelIntra(f, table_only, &out);
  EXPECT_FALSE(out.labels[static_cast<size_t>(Extremity::kLeftHand)].present &&
               out.labels[static_cast<size_t>(Extremity::kRightHand)].present &&
               out.labels[static_cast<size_t>(Extremity::kLeftHand)].position.y == 160 &&
               out.labels[static_cast<size_t>(Extremity::kRightHand)].position.y == 160)
      << "without verification the table alone should have mislabelled a hand";
}

TEST(LabelIntra, ThreePointsHeadHandFeet) {
  // Fig. 2.18 (c) left: one hand raised clear, the feet joined. The hand passes the tests.
  const IntraFeatures f = Make({{160, 20}, {240, 40}, {160, 230}}, {160, 120}, 230);
  LabelledFrame out;
  LabelIntra(f, IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kHeadHandFeet);
  ExpectAt(out, Extremity::kHead, {160, 20});
  ExpectAt(out, Extremity::kLeftHand, {240, 40});  // image right = subject's left
  EXPECT_FALSE(out.labels[static_cast<size_t>(Extremity::kRightHand)].present);
  ExpectAt(out, Extremity::kLeftFoot, {160, 230});  // joined feet: both labels
  ExpectAt(out, Extremity::kRightFoot, {160, 230});
  EXPECT_TRUE(out.feet_joined);
  EXPECT_EQ(out.reliability, 8);
}

TEST(LabelIntra, ThreePointsHeadFootFoot) {
  // Fig. 2.18 (c) right: both feet apart, hands against the body. C fails the tests.
  const IntraFeatures f = Make({{160, 20}, {200, 225}, {120, 230}}, {160, 120}, 230);
  LabelledFrame out;
  LabelIntra(f, IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kHeadFootFoot);
  ExpectAt(out, Extremity::kHead, {160, 20});
  ExpectAt(out, Extremity::kLeftFoot, {200, 225});
  ExpectAt(out, Extremity::kRightFoot, {120, 230});
  EXPECT_FALSE(out.feet_joined);
  for (Extremity e : {Extremity::kLeftHand, Extremity::kRightHand}) {
    EXPECT_FALSE(out.labels[static_cast<size_t>(e)].present);
  }
}

TEST(LabelIntra, FourPointsBothConfigurations) {
  LabelledFrame out;
  // Fig. 2.18 (b) left: two hands out, feet joined.
  LabelIntra(Make({{160, 20}, {80, 60}, {240, 60}, {160, 230}}, {160, 120}, 230), IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kHeadHandHandFeet);
  ExpectAt(out, Extremity::kRightHand, {80, 60});
  ExpectAt(out, Extremity::kLeftHand, {240, 60});
  ExpectAt(out, Extremity::kLeftFoot, {160, 230});
  ExpectAt(out, Extremity::kRightFoot, {160, 230});
  // Fig. 2.18 (b) right: one hand out, feet apart.
  LabelIntra(Make({{160, 20}, {80, 60}, {200, 228}, {120, 230}}, {160, 120}, 230), IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kHeadHandFootFoot);
  ExpectAt(out, Extremity::kHead, {160, 20});
  ExpectAt(out, Extremity::kRightHand, {80, 60});
  ExpectAt(out, Extremity::kLeftFoot, {200, 228});
  ExpectAt(out, Extremity::kRightFoot, {120, 230});
}

TEST(LabelIntra, TwoPointsHeadFeet) {
  LabelledFrame out;
  LabelIntra(Make({{160, 230}, {165, 20}}, {160, 120}, 230), IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kHeadFeet);
  ExpectAt(out, Extremity::kHead, {165, 20});
  ExpectAt(out, Extremity::kLeftFoot, {160, 230});
  ExpectAt(out, Extremity::kRightFoot, {160, 230});
  EXPECT_EQ(out.reliability, 7);
}

TEST(LabelIntra, HeadFollowsTheTiltedTorsoAxis) {
  // Leaning 45 degrees to the image's right: the head is the point along the axis, not the
  // highest one (a hand raised straight up).
  IntraFeatures f = Make({{230, 50}, {160, 10}, {160, 230}}, {160, 120}, 230);
  f.torso_angle = -kPi / 4;  // axis through the CoG toward the upper right
  LabelledFrame out;
  LabelIntra(f, IntraOptions{}, &out);
  ExpectAt(out, Extremity::kHead, {230, 50});
}

TEST(LabelIntra, BadInputHasDefinedOutput) {
  LabelledFrame out;
  // No point.
  LabelIntra(IntraFeatures{}, IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kNone);
  for (const auto& l : out.labels) EXPECT_FALSE(l.present);
  EXPECT_EQ(out.reliability, 5);
  // One point above the CoG: head; below: joined feet.
  LabelIntra(Make({{160, 20}}, {160, 120}, 230), IntraOptions{}, &out);
  EXPECT_EQ(out.configuration, Configuration::kSingle);
  ExpectAt(out, Extremity::kHead, {160, 20});
  LabelIntra(Make({{160, 229}}, {160, 120}, 230), IntraOptions{}, &out);
  ExpectAt(out, Extremity::kLeftFoot, {160, 229});
  ExpectAt(out, Extremity::kRightFoot, {160, 229});
  // Seven points: the strongest five (intensity grows with the index in Make) are labelled.
  IntraFeatures seven = Make({{150, 150}, {170, 150}, {160, 20}, {100, 60}, {220, 60}, {190, 230}, {130, 230}}, {160, 120}, 230);
  LabelIntra(seven, IntraOptions{}, &out);
  EXPECT_EQ(out.points_used, 5);
  EXPECT_EQ(out.configuration, Configuration::kHeadHandHandFootFoot);
  ExpectAt(out, Extremity::kHead, {160, 20});
  for (const auto& l : out.labels) EXPECT_GE(l.source, 2);
  // Distances missing (points not linked to the skeleton), no torso axis: still labelled.
  IntraFeatures broken = Make({{160, 20}, {100, 60}, {220, 60}, {190, 230}, {130, 230}}, {160, 120}, 230);
  broken.geodesic.assign(25, INFINITY);
  broken.from_cog.clear();
  broken.torso_valid = false;
  LabelIntra(broken, IntraOptions{}, &out);
  ExpectAt(out, Extremity::kHead, {160, 20});
  ExpectAt(out, Extremity::kLeftFoot, {190, 230});
}

TEST(LabelIntra, ReliabilityIsEquation41Capped) {
  LabelledFrame out;
  IntraFeatures f = Make({{160, 20}, {160, 230}}, {160, 120}, 230);
  f.loops = 2;
  LabelIntra(f, IntraOptions{}, &out);
  EXPECT_EQ(out.reliability, 9);  // 5 + 2 + 2
  f.loops = 7;
  LabelIntra(f, IntraOptions{}, &out);
  EXPECT_EQ(out.reliability, 10);
}

TEST(TrackRows, MatchTheDesignTrackFormatWithReliability) {
  LabelledFrame out;
  LabelIntra(Make({{160, 20}, {160, 230}}, {160, 120}, 230), IntraOptions{}, &out);
  std::string csv = std::string(kTrackCsvHeader) + "\n";
  AppendTrackRows(out, &csv);
  EXPECT_EQ(csv,
            "frame,label,x,y,intensity,reliability\n"
            "3,head,160.0,20.0,10.000,7\n"
            "3,left_foot,160.0,230.0,11.000,7\n"
            "3,right_foot,160.0,230.0,11.000,7\n");
}

TEST(IntraOptions, Validity) {
  std::string why;
  EXPECT_TRUE(IntraOptions{}.IsValid(&why));
  IntraOptions bad;
  bad.max_points = 0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_points"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::label
