// Key reduction for sampled animation channels: drop the keys that linear interpolation
// between their neighbours reproduces within a bound (Ramer-Douglas-Peucker on the channel's
// curve over time), so a held pose or a steady swing costs a few keys instead of one a frame.
//
// The bound is per channel: an angle for rotations (the angle between the interpolated and the
// original rotation, sign-agnostic), a distance for translations. What a joint's world
// position then moves by also depends on the chain above it; exporters report the measured
// world error (docs/PERFORMANCE.md, docs/EXPORT.md).
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace geomocap::exporters {

// The indices to keep, increasing, always the first and the last (one index for one value,
// none for none), for values sampled at a constant rate and interpolated linearly. A tolerance
// of 0 or less keeps every key.
std::vector<int> ReduceVectorKeys(std::span<const Eigen::Vector3d> values, double tolerance);
// The same for rotations interpolated by slerp along the shortest arc; tolerance in radians.
std::vector<int> ReduceRotationKeys(std::span<const Eigen::Quaterniond> values, double tolerance_rad);

}  // namespace geomocap::exporters
