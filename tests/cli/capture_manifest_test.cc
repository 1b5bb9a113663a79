// batch capture's manifest and folder listing, the option groups every job is given and the
// summary table, without the binary (src/cli/capture_manifest.h, capture_table.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "capture_manifest.h"
#include "capture_table.h"
#include "support/test_paths.h"

namespace geomocap::cli {
namespace {

namespace fs = std::filesystem;

void Write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

TEST(CaptureManifest, ReadsLinesResolvingPathsBesideTheManifest) {
  const fs::path dir = test::MakeTempDir("manifest_read");
  Write(dir / "plate.png", "x");
  Write(dir / "takes.tsv",
        "# name\tfront\tside\toptions\n"
        "\n"
        "walk\tfront.avi\n"
        "jump\tjump/front.avi\t-\t--background plate.png --height 1.8\n"
        "turn\t/abs/front.avi\tside.avi\t--background=plate.png --profile \"my profile\"\n");
  auto items = LoadCaptureManifest(dir / "takes.tsv");
  ASSERT_TRUE(items.ok()) << items.status().message();
  ASSERT_EQ(items->size(), 3u);
  EXPECT_EQ((*items)[0].name, "walk");
  EXPECT_EQ((*items)[0].front, dir / "front.avi");
  EXPECT_TRUE((*items)[0].side.empty());
  EXPECT_EQ((*items)[0].origin, "manifest '" + (dir / "takes.tsv").string() + "' line 3");
  EXPECT_TRUE((*items)[1].side.empty());  // "-": one view
  EXPECT_EQ((*items)[1].options, (std::vector<std::string>{"--background", (dir / "plate.png").string(), "--height", "1.8"}));
  EXPECT_EQ((*items)[2].front, fs::path("/abs/front.avi"));
  EXPECT_EQ((*items)[2].side, dir / "side.avi");
  // A file beside the manifest is resolved, also as --opt=value; a value that names no file stays.
  EXPECT_EQ((*items)[2].options, (std::vector<std::string>{"--background=" + (dir / "plate.png").string(), "--profile", "my profile"}));
  fs::remove_all(dir);
}

TEST(CaptureManifest, NamesTheLineOfEachError) {
  const fs::path dir = test::MakeTempDir("manifest_errors");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"walk\n", "line 1: expected name <TAB> front_video [<TAB> side_video [<TAB> options]], got 1 tab-separated field(s)"},
      {"# c\nwalk\t\n", "line 2: expected name"},
      {"a\tb\tc\td\te\n", "got 5 tab-separated field(s)"},
      {".hidden\tfront.avi\n", "line 1: clip name '.hidden': must be non-empty, not start with '.'"},
      {"a/b\tfront.avi\n", "clip name 'a/b'"},
      {"walk\tfront.avi\t\t-o x.bvh\n", "line 1: capture option -o: set by batch capture itself"},
      {"walk\tfront.avi\t\tstray.avi\n", "line 1: capture options: 'stray.avi' is not an option"},
  };
  for (const auto& [text, message] : cases) {
    Write(dir / "m.tsv", text);
    auto items = LoadCaptureManifest(dir / "m.tsv");
    ASSERT_FALSE(items.ok()) << text;
    EXPECT_NE(items.status().message().find(message), std::string::npos) << items.status().message();
  }
  EXPECT_NE(LoadCaptureManifest(dir / "missing.tsv").status().message().find("cannot open"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CaptureManifest, FolderListsVisibleVideosOnly) {
  const fs::path dir = test::MakeTempDir("manifest_folder");
  for (const char* name : {"walk.avi", "jump.MP4", ".hidden.avi", "notes.txt"}) Write(dir / name, "x");
  fs::create_directories(dir / "sub.avi");  // a folder, not a video
  auto items = ListCaptureFolder(dir);
  ASSERT_TRUE(items.ok()) << items.status().message();
  std::vector<std::string> names;
  for (const CaptureItem& i : *items) names.push_back(i.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"jump", "walk"}));
  EXPECT_NE(ListCaptureFolder(dir / "walk.avi").status().message().find("not a folder"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CaptureManifest, OptionsGroupAndALineOverridesTheShared) {
  auto shared = GroupOptions({"--height", "1.8", "-q", "--target=unity", "--background", "a.png"});
  ASSERT_TRUE(shared.ok());
  ASSERT_EQ(shared->size(), 4u);
  auto own = GroupOptions({"--target", "blender", "--height=1.6"});
  ASSERT_TRUE(own.ok());
  EXPECT_EQ(MergeOptions(*shared, *own),
            (std::vector<std::string>{"-q", "--background", "a.png", "--target", "blender", "--height=1.6"}));
  EXPECT_TRUE(GroupOptions({"--offset", "-1.5", "-.5"}).ok());  // negative numbers are values
  EXPECT_FALSE(GroupOptions({"--glb", "x.glb"}).ok());
  EXPECT_FALSE(GroupOptions({"video.avi"}).ok());
  EXPECT_EQ(SplitOptions("  --a  \"b c\" d\t\"\" "), (std::vector<std::string>{"--a", "b c", "d", ""}));
}

TEST(CaptureManifest, Shards) {
  size_t i = 9, n = 9;
  EXPECT_TRUE(ParseShard("0/1", &i, &n));
  EXPECT_EQ(i, 0u);
  EXPECT_EQ(n, 1u);
  EXPECT_TRUE(ParseShard("3/4", &i, &n));
  EXPECT_EQ(i, 3u);
  for (const char* bad : {"4/4", "0/0", "-1/4", "1/ 4", "1", "a/b", "1/4/5", "1234567890/9999999999", ""}) {
    EXPECT_FALSE(ParseShard(bad, &i, &n)) << bad;
  }
}

TEST(CaptureTable, OneRowPerClipAndTheTotals) {
  std::vector<CaptureItem> items(4);
  items[0].name = "walk";
  items[1].name = "jump";
  items[2].name = "turn";
  items[3].name = "wave";
  std::vector<ClipOutcome> outcomes(4);
  outcomes[0] = {ClipOutcome::State::kDone, "", 30, 2, 1, 3, 4.25};
  outcomes[1] = {ClipOutcome::State::kSkipped, "", 20, 0, 0, 1, -1};
  outcomes[2] = {ClipOutcome::State::kFailed, "video 'a|b.avi': " + std::string(1000, 'x'), -1, -1, -1, -1, 0.5};
  outcomes[3] = {};  // not started
  const std::string md = CaptureTable(items, outcomes);
  EXPECT_TRUE(md.starts_with("| clip | status | frames | seconds | lost | merged | inferred |\n")) << md;
  EXPECT_NE(md.find("| walk | done | 30 | 4.2 | 2 | 1 | 3 |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| jump | skipped | 20 | - | 0 | 0 | 1 |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| turn | FAILED: video 'a/b.avi': xxx"), std::string::npos) << md;  // '|' kept out of the cell
  EXPECT_NE(md.find("more bytes) | - | 0.5 | - | - | - |\n"), std::string::npos) << md;  // the message cut
  EXPECT_NE(md.find("| wave | not started | - | - | - | - | - |\n"), std::string::npos) << md;
  EXPECT_TRUE(md.ends_with("| total (4) | 1 done, 1 skipped, 1 FAILED, 1 interrupted or not started | 50 | 4.8 | 2 | 1 | 4 |\n")) << md;
}

}  // namespace
}  // namespace geomocap::cli
