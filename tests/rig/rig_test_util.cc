#include "rig/rig_test_util.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "support/test_paths.h"

namespace geomocap::rig::test {

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

std::filesystem::path FixturePath(const std::string& name) {
  return ::geomocap::test::SourceDir() / "tests" / "data" / "bvh" / name;
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  EXPECT_TRUE(file.good()) << "cannot open " << path;
  std::ostringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

int LineOf(std::string_view text, std::string_view needle, int occurrence) {
  size_t pos = 0;
  for (int k = 0; k < occurrence; ++k) {
    pos = text.find(needle, k == 0 ? 0 : pos + 1);
    if (pos == std::string_view::npos) return 0;
  }
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

std::string ReplaceOnce(std::string text, std::string_view from, std::string_view to) {
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "'" << from << "' not in the text";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

std::vector<Eigen::Isometry3d> WorldTransforms(const Skeleton& skeleton, const Pose& pose) {
  std::vector<Eigen::Isometry3d> world(skeleton.joints.size(), Eigen::Isometry3d::Identity());
  EXPECT_TRUE(ComputeWorldTransforms(skeleton, pose, world));
  return world;
}

::testing::AssertionResult DataErrorAt(const StatusOr<BvhClip>& result, const std::string& name, int line,
                                       std::string_view expectation) {
  if (result.ok()) return ::testing::AssertionFailure() << "parsed without error";
  const Status& s = result.status();
  const std::string where = name + ":" + std::to_string(line) + ":";
  if (s.code() != StatusCode::kDataError) return ::testing::AssertionFailure() << "not a data error: " << s.ToString();
  if (s.message().find(where) == std::string::npos) {
    return ::testing::AssertionFailure() << "message lacks '" << where << "': " << s.message();
  }
  if (s.message().find(expectation) == std::string::npos) {
    return ::testing::AssertionFailure() << "message lacks '" << expectation << "': " << s.message();
  }
  return ::testing::AssertionSuccess() << s.message();
}

}  // namespace geomocap::rig::test
