#include "geomocap/io/candidates_csv.h"

#include <gtest/gtest.h>

namespace geomocap::io {
namespace {

const std::string kHeader = std::string(kCandidatesCsvHeader) + "\n";

TEST(CandidatesCsv, RoundTrip) {
  FrameCandidates a;
  a.frame = 0;
  a.candidates = {{{10.f, 20.5f}, 3.25f, 12}, {{11.f, 99.f}, 40.f, 200}};
  FrameCandidates b;
  b.frame = 4;
  b.candidates = {{{1.f, 2.f}, 0.5f, 0}};
  std::string text = kHeader;
  AppendCandidateRows(a, &text);
  AppendCandidateRows(b, &text);
  auto parsed = ParseCandidatesCsv(text, "mem.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  ASSERT_EQ(parsed->size(), 2u);
  EXPECT_EQ((*parsed)[0].frame, 0);
  EXPECT_EQ((*parsed)[1].frame, 4);  // frames without rows are simply absent
  ASSERT_EQ((*parsed)[0].candidates.size(), 2u);
  EXPECT_FLOAT_EQ((*parsed)[0].candidates[0].position.y, 20.5f);
  EXPECT_FLOAT_EQ((*parsed)[0].candidates[0].intensity, 3.25f);
  EXPECT_EQ((*parsed)[0].candidates[1].contour_index, 200);
}

TEST(CandidatesCsv, AcceptsWindowsLineEnds) {
  auto parsed = ParseCandidatesCsv(std::string(kCandidatesCsvHeader) + "\r\n0,0,1,2,3,4\r\n", "crlf.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  EXPECT_EQ(parsed->at(0).candidates.size(), 1u);
}

struct BadCase {
  std::string text;
  std::string expected;  // substring of the message
};

TEST(CandidatesCsv, ErrorsNameLineAndField) {
  const BadCase cases[] = {
      {"", "empty file"},
      {"frame,label,x,y\n", "bad.csv:1: expected the header"},
      {kHeader + "0,0,1,2,3\n", "bad.csv:2: expected 6 fields, found 5"},
      {kHeader + "0,0,1,2,3,4,5\n", "expected 6 fields, found 7"},
      {kHeader + "x,0,1,2,3,4\n", "bad.csv:2: field 'frame'"},
      {kHeader + "0,0,abc,2,3,4\n", "field 'x' is not a finite number"},
      {kHeader + "0,0,1,nan,3,4\n", "field 'y' is not a finite number"},
      {kHeader + "0,0,1,2,inf,4\n", "field 'intensity'"},
      {kHeader + "0,0,1,2,3,-4\n", "field 'contour_index'"},
      {kHeader + "0,1,1,2,3,4\n", "field 'index' is 1, expected 0"},
      {kHeader + "3,0,1,2,3,4\n1,0,1,2,3,4\n", "bad.csv:3: frame 1 comes after frame 3"},
  };
  for (const BadCase& c : cases) {
    auto parsed = ParseCandidatesCsv(c.text, "bad.csv");
    ASSERT_FALSE(parsed.ok()) << c.text;
    EXPECT_EQ(parsed.status().code(), StatusCode::kDataError);
    EXPECT_NE(parsed.status().message().find(c.expected), std::string::npos)
        << "message: " << parsed.status().message() << "\nexpected: " << c.expected;
  }
}

TEST(CandidatesCsv, MissingFileIsNotFound) {
  auto parsed = ReadCandidatesCsv("/nonexistent/candidates.csv");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().code(), StatusCode::kNotFound);
  EXPECT_NE(parsed.status().message().find("/nonexistent/candidates.csv"), std::string::npos);
}

}  // namespace
}  // namespace geomocap::io
