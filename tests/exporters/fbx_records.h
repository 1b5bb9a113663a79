// A reader of binary FBX records for the FBX writer's tests: the file as its tree of records
// and typed properties, to check what the readers we test with do not show as stored (the
// Euler curves before a reader turns them into rotations, GlobalSettings, the footer).
// Versions 7100-7400 (32-bit offsets) and 7500+ (64-bit); arrays raw or zlib-compressed are
// not told apart: a compressed array is refused.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "geomocap/core/status.h"

namespace geomocap::exporters::test_fbx {

using Value = std::variant<bool, std::int64_t, double, std::string, std::vector<std::int64_t>, std::vector<double>>;

struct Node {
  std::string name;
  std::vector<Value> properties;  // integers of every width as int64, floats as double
  std::vector<Node> children;

  const Node* Child(const std::string& n) const;
  std::vector<const Node*> Children(const std::string& n) const;
  // The Properties70 entry named `p` (its values after name, type, label and flags), or null.
  const Node* Property70(const std::string& p) const;
  double Number(size_t i) const;             // property i as a number
  const std::string& Text(size_t i) const;   // property i as a string
};

struct File {
  std::uint32_t version = 0;
  Node root;                    // the top-level records as its children
  size_t footer_bytes = 0;      // bytes after the closing null record
};

// DataError naming the offset for anything malformed.
StatusOr<File> ParseFbx(const std::string& bytes);

}  // namespace geomocap::exporters::test_fbx
