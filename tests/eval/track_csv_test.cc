// The track reader: columns by name, noise rows skipped, and every error path with its line.
#include "geomocap/eval/track_csv.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "eval/truth_fixture.h"
#include "support/test_paths.h"

namespace geomocap::eval {
namespace {

TEST(TrackCsv, ReadsTheScenarioTrack) {
  auto track = ParseTrackCsv(test::ScenarioTrackCsv(), "track.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  ASSERT_EQ(track->frames.size(), 3u);  // frame 3 has no rows
  EXPECT_EQ(track->frames[1].frame, 1);
  EXPECT_TRUE(track->frames[1].present[kHead]);
  EXPECT_FALSE(track->frames[1].present[kLeftHand]);
  EXPECT_FLOAT_EQ(track->frames[1].position[kHead].y, 15.f);
  EXPECT_FLOAT_EQ(track->frames[2].position[kLeftHand].x, 5.f);
  EXPECT_EQ(track->noise_rows, 0);
  EXPECT_EQ(track->source, "track.csv");
  EXPECT_TRUE(track->warnings.empty());
}

TEST(TrackCsv, ColumnsByNameExtraColumnsNoiseRowsAndAnyFrameOrder) {
  const std::string text =
      "label , y,state,frame,x,reliability\r\n"
      "\r\n"
      "head,3.5,tracked,4,20.25,7\r\n"
      "noise,9,raw,4,9,0\r\n"
      "left_foot,27,tracked,0,27,5\r\n"
      "noise,1,raw,0,1,0\r\n";
  auto track = ParseTrackCsv(text, "t.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  ASSERT_EQ(track->frames.size(), 2u);
  EXPECT_EQ(track->frames[0].frame, 0);  // sorted by frame
  EXPECT_TRUE(track->frames[0].present[kLeftFoot]);
  EXPECT_EQ(track->frames[1].frame, 4);
  EXPECT_FLOAT_EQ(track->frames[1].position[kHead].x, 20.25f);
  EXPECT_FLOAT_EQ(track->frames[1].position[kHead].y, 3.5f);
  EXPECT_EQ(track->noise_rows, 2);
  ASSERT_EQ(track->warnings.size(), 2u);
  EXPECT_NE(track->warnings[0].find("state, reliability"), std::string::npos) << track->warnings[0];
  EXPECT_NE(track->warnings[1].find("2 rows labelled 'noise'"), std::string::npos) << track->warnings[1];
}

TEST(TrackCsv, ToleratesAByteOrderMark) {
  auto track = ParseTrackCsv("\xEF\xBB\xBF" "frame,label,x,y\n2,head,1,2\n", "bom.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  ASSERT_EQ(track->frames.size(), 1u);
  EXPECT_EQ(track->frames[0].frame, 2);
}

TEST(TrackCsv, HeaderOnlyIsAnEmptyTrack) {
  auto track = ParseTrackCsv("frame,label,x,y\n", "t.csv");
  ASSERT_TRUE(track.ok()) << track.status().message();
  EXPECT_TRUE(track->frames.empty());
}

struct BadCase {
  std::string text;
  std::string expected;  // substring of the message
};

TEST(TrackCsv, EveryErrorNamesFileLineAndField) {
  const std::string h = "frame,label,x,y,intensity\n";
  const BadCase cases[] = {
      {"", "t.csv: empty file"},
      {"frame,label,x\n0,head,1\n", "t.csv:1: header lacks the column 'y'"},
      {"frame,label,x,y,x\n", "t.csv:1: header names column 'x' twice"},
      {"frame,,label,x,y\n", "t.csv:1: header column 2 has no name"},
      {h + "0,head,1,2,3\n0,left_hand,1,2\n", "t.csv:3: expected 5 fields (as in the header), found 4"},
      {h + "-1,head,1,2,3\n", "t.csv:2: field 'frame': '-1' is not a non-negative integer"},
      {h + "1.5,head,1,2,3\n", "t.csv:2: field 'frame'"},
      {h + "0,hand,1,2,3\n", "t.csv:2: field 'label': unknown label 'hand'"},
      {h + "0,Head,1,2,3\n", "t.csv:2: field 'label': unknown label 'Head'"},
      {h + "0,head,abc,2,3\n", "t.csv:2: field 'x': 'abc' is not a finite number"},
      {h + "0,head,1,nan,3\n", "t.csv:2: field 'y': 'nan' is not a finite number"},
      {h + "0,head,1,inf,3\n", "t.csv:2: field 'y'"},
      {h + "0,head,1,,3\n", "t.csv:2: field 'y'"},
      {h + "0,head,1,2,3\n1,head,1,2,3\n0,head,5,5,3\n",
       "t.csv:4: frame 0 has a second 'head' row (the first is on line 2)"},
  };
  for (const BadCase& c : cases) {
    auto track = ParseTrackCsv(c.text, "t.csv");
    ASSERT_FALSE(track.ok()) << c.text;
    EXPECT_EQ(track.status().code(), StatusCode::kDataError);
    EXPECT_NE(track.status().message().find(c.expected), std::string::npos)
        << "got: " << track.status().message() << "\nwanted: " << c.expected;
  }
}

TEST(TrackCsv, ReadsFromFileAndNamesAMissingOne) {
  const std::filesystem::path dir = geomocap::test::MakeTempDir("eval-track");
  std::ofstream(dir / "track.csv") << test::ScenarioTrackCsv() << "3,left_hand,1,x,0\n";
  auto bad = ReadTrackCsv(dir / "track.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find((dir / "track.csv").string() + ":15: field 'y'"), std::string::npos)
      << bad.status().message();
  auto missing = ReadTrackCsv(dir / "nope.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("nope.csv"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geomocap::eval
