// Shared helpers and named tolerances for the rig tests.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/rig/bvh_reader.h"
#include "geomocap/rig/kinematics.h"

namespace geomocap::rig::test {

// Hand-computed positions and exact rotations: only floating-point rounding separates them.
inline constexpr double kExactTolerance = 1e-9;  // file units / radians
// Values printed with 4-6 decimals in real files (offsets repeated in 6-channel files).
inline constexpr double kPrintedTolerance = 1e-3;  // file units

// Angle of the rotation taking a to b, radians in [0, pi]: sign-agnostic (q and -q are equal).
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// tests/data/bvh/<name>, and its content.
std::filesystem::path FixturePath(const std::string& name);
std::string ReadText(const std::filesystem::path& path);

// 1-based number of the line holding the `occurrence`-th match of `needle`; 0 when absent.
int LineOf(std::string_view text, std::string_view needle, int occurrence = 1);

// `text` with the first `from` replaced by `to`; fails the test when `from` is absent.
std::string ReplaceOnce(std::string text, std::string_view from, std::string_view to);

// World transforms of `pose`, through ComputeWorldTransforms (fails the test when it refuses).
std::vector<Eigen::Isometry3d> WorldTransforms(const Skeleton& skeleton, const Pose& pose);

// A DataError whose message carries "<name>:<line>:" and `expectation`.
::testing::AssertionResult DataErrorAt(const StatusOr<BvhClip>& result, const std::string& name, int line,
                                       std::string_view expectation);

// Number of calls to the global operator new since the program started (alloc_counter.cc).
long AllocationCount();

}  // namespace geomocap::rig::test
