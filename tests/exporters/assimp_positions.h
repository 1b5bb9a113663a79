// Reading an exported scene back through assimp's importers for the exporter tests: every
// node's world position at a time, from the imported node tree and animation keys.
#pragma once

#include <map>
#include <string>

#include <Eigen/Core>

struct aiScene;

namespace geomocap::exporters::test_assimp {

// World positions of every node at `seconds` into animation `animation`, by name: each node's
// transform with its channel's keys (the key nearest the time, where it has keys) replacing
// the default's translation, rotation and scale.
std::map<std::string, Eigen::Vector3d> ImportedPositions(const aiScene* scene, double seconds, unsigned animation = 0);

}  // namespace geomocap::exporters::test_assimp
