// The body model: fixed primitive layout, extremities ending at their tips, shapes and clothing.
#include "geomocap/synth/body.h"

#include <gtest/gtest.h>

#include "synth_test_util.h"

namespace geomocap::synth {
namespace {

using rig::BoneRole;

std::vector<Primitive> Body(const BodyOptions& o, const PreparedMotion& m = test::Posed({})) {
  SubjectContext ctx;
  SubjectFrame f;
  SubjectAt(m, 0, &ctx, &f);
  std::vector<Primitive> b;
  BuildBody(f.roles, o, &b);
  return b;
}

double Width(const std::vector<Primitive>& b, Label label) {
  return b[static_cast<size_t>(ExtremityPrimitive(label))].radius_b;
}

TEST(Body, ExtremitiesEndExactlyAtTheirTips) {
  SubjectContext ctx;
  SubjectFrame f;
  SubjectAt(test::Posed({{"left_shoulder", {0, -30, -60}}, {"right_elbow", {0, 60, 0}}}), 0, &ctx, &f);
  std::vector<Primitive> b;
  BuildBody(f.roles, {}, &b);
  const std::pair<Label, BoneRole> tips[] = {{Label::kHead, BoneRole::kHeadTop},
                                             {Label::kLeftHand, BoneRole::kLeftHandTip},
                                             {Label::kRightHand, BoneRole::kRightHandTip},
                                             {Label::kLeftFoot, BoneRole::kLeftToe},
                                             {Label::kRightFoot, BoneRole::kRightToe}};
  for (const auto& [label, role] : tips) {
    const Primitive& p = b[static_cast<size_t>(ExtremityPrimitive(label))];
    EXPECT_EQ(p.part, RegionPart(label));
    EXPECT_NEAR((f.roles[static_cast<size_t>(role)] - p.b).norm(), p.radius_b, 1e-9) << LabelName(label);
  }
}

TEST(Body, LayoutIsFixedSoBuffersAreReused) {
  std::vector<Primitive> b;
  SubjectContext ctx;
  SubjectFrame f;
  SubjectAt(test::Posed({}), 0, &ctx, &f);
  BuildBody(f.roles, {}, &b);
  const size_t n = b.size();
  const Primitive* data = b.data();
  BuildBody(f.roles, {}, &b);
  EXPECT_EQ(b.size(), n);
  EXPECT_EQ(b.data(), data);
  BodyOptions skirt;
  skirt.clothing = Clothing::kSkirt;
  EXPECT_EQ(Body(skirt).size(), n + 1);
  EXPECT_EQ(Body(skirt).back().part, BodyPart::kSkirt);
}

TEST(Body, ShapesAndClothingChangeTheRightRadii) {
  BodyOptions thin, broad, child, loose;
  thin.shape = BodyShape::kThin;
  broad.shape = BodyShape::kBroad;
  child.shape = BodyShape::kChild;
  loose.clothing = Clothing::kLoose;
  const auto avg = Body({}), t = Body(thin), br = Body(broad), c = Body(child), l = Body(loose);
  EXPECT_LT(Width(t, Label::kLeftHand), Width(avg, Label::kLeftHand));
  EXPECT_GT(Width(br, Label::kLeftHand), Width(avg, Label::kLeftHand));
  EXPECT_GT(Width(c, Label::kHead), 1.3 * Width(avg, Label::kHead));
  // Loose sleeves widen toward the wrist: the forearm's wrist end is wider than its elbow end.
  for (const Primitive& p : l) {
    if (p.part == BodyPart::kLeftForearm || p.part == BodyPart::kRightShin) {
      EXPECT_GT(p.radius_b, p.radius_a);
    }
  }
  EXPECT_EQ(LimbLengthFactor(BodyShape::kChild), 0.85);
  // Radii scale with the subject's height.
  BodyOptions small;
  small.height_m = 0.875;
  EXPECT_NEAR(Width(Body(small, test::Posed({}, 0.875)), Label::kHead), 0.5 * Width(avg, Label::kHead), 1e-12);
}

TEST(Body, LabelsRegionsAndLimbs) {
  EXPECT_STREQ(LabelName(Label::kRightFoot), "right_foot");
  EXPECT_EQ(LimbParts(Label::kLeftHand), PartBit(BodyPart::kLeftForearm) | PartBit(BodyPart::kLeftHand));
  EXPECT_EQ(LimbParts(Label::kRightFoot), PartBit(BodyPart::kRightShin) | PartBit(BodyPart::kRightFoot));
  EXPECT_EQ(LimbParts(Label::kHead), PartBit(BodyPart::kHead));
  for (BodyShape s : {BodyShape::kAverage, BodyShape::kThin, BodyShape::kBroad, BodyShape::kChild}) {
    BodyShape back;
    ASSERT_TRUE(ParseBodyShape(BodyShapeName(s), &back));
    EXPECT_EQ(back, s);
  }
  Clothing c;
  EXPECT_TRUE(ParseClothing("skirt", &c));
  EXPECT_EQ(c, Clothing::kSkirt);
  EXPECT_FALSE(ParseClothing("kilt", &c));
  BodyOptions bad;
  bad.height_m = -1;
  EXPECT_NE(bad.Validate().message().find("height_m"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::synth
