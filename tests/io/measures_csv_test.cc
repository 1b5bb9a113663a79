// The silhouette measures beside a candidate dump: round trip, line endings, errors naming the
// line and the field.
#include "geomocap/io/measures_csv.h"

#include <cmath>

#include <gtest/gtest.h>

namespace geomocap::io {
namespace {

TEST(MeasuresCsv, RoundTrip) {
  std::string text = std::string(kMeasuresCsvHeader) + "\n";
  FrameMeasures a;
  a.frame = 0;
  a.measures = SilhouetteMeasures{{160.25f, 120.5f}, 200, 21.5f, 219, static_cast<float>(3.14159265 / 2), true};
  FrameMeasures b = a;
  b.frame = 4;
  b.measures.torso_valid = false;
  b.measures.torso_angle = 0.1f;
  AppendMeasuresRow(a, &text);
  AppendMeasuresRow(b, &text);
  auto r = ParseMeasuresCsv(text, "m.csv");
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].frame, 4);
  EXPECT_FLOAT_EQ((*r)[0].measures.centre_of_gravity.x, 160.25f);
  EXPECT_FLOAT_EQ((*r)[0].measures.head_limit_y, 21.5f);
  EXPECT_NEAR((*r)[0].measures.torso_angle, 3.14159265 / 2, 1e-4);
  EXPECT_TRUE((*r)[0].measures.torso_valid);
  EXPECT_FALSE((*r)[1].measures.torso_valid);
  EXPECT_NEAR((*r)[1].measures.torso_angle, 0.1, 1e-4);
  std::string crlf = text;
  for (size_t p = crlf.find('\n'); p != std::string::npos; p = crlf.find('\n', p + 2)) crlf.replace(p, 1, "\r\n");
  EXPECT_TRUE(ParseMeasuresCsv(crlf, "crlf.csv").ok());
}

TEST(MeasuresCsv, ErrorsNameLineAndField) {
  const std::string h = std::string(kMeasuresCsvHeader) + "\n";
  const struct {
    std::string text;
    std::string expected;
  } cases[] = {
      {"", "m.csv: empty file"},
      {"frame,x\n", "m.csv:1: expected the header"},
      {h + "0,1,2,3\n", "m.csv:2: expected 8 fields, found 4"},
      {h + "-1,1,2,3,4,5,6,1\n", "m.csv:2: field 'frame'"},
      {h + "0,1,2,0,4,5,6,1\n", "m.csv:2: field 'height' must be positive"},
      {h + "0,1,2,3,4,inf,6,1\n", "m.csv:2: field 'bottom_y' is not a finite number"},
      {h + "0,1,2,3,4,5,6,2\n", "m.csv:2: field 'torso_valid' is not 0 or 1"},
      {h + "3,1,2,3,4,5,6,1\n2,1,2,3,4,5,6,1\n", "m.csv:3: frame 2 comes after frame 3"},
  };
  for (const auto& c : cases) {
    auto r = ParseMeasuresCsv(c.text, "m.csv");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_NE(r.status().message().find(c.expected), std::string::npos) << r.status().message();
  }
  auto missing = ReadMeasuresCsv("/nonexistent/m.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/m.csv"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::io
