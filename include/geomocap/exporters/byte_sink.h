// Where a streaming writer (StreamBvh, StreamGlb, the capture report) puts its bytes, in order:
// an AtomicFile's Write, a string's append. One definition for every writer.
#pragma once

#include <functional>
#include <string_view>

namespace geomocap::exporters {

using ByteSink = std::function<void(std::string_view)>;

}  // namespace geomocap::exporters
