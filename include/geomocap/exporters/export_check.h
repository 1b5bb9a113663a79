// The check every writer runs before it writes a byte (BVH, glTF/GLB, FBX and Collada through
// assimp): one rule, so that no format takes values another refuses.
//
// A clip read from a file can hold finite values that no longer are once written: a BVH root
// position of 1e308 is a valid double, times 100 (metres to centimetres) or as a 32-bit float
// (glTF, FBX and Collada store floats) it is infinite, and the file would hold +-Infinity that
// importers choke on. So the positions are checked as the writer will store them: scaled to the
// file's unit and, for float formats, within the float range.
#pragma once

#include <string_view>

#include "geomocap/core/status.h"
#include "geomocap/rig/pose.h"

namespace geomocap::exporters {

enum class StoredAs { kDouble, kFloat };

// Ok, or InvalidArgument "FORMAT export: ..." naming the frame, the joint and the value: the
// clip invalid (rig::Clip::Validate: non-finite values, quaternions not of unit norm, ...), no
// frames, or a position (rest offset, End Site, root or local translation) that times
// `units_per_metre` is not finite in the stored type.
Status CheckClipForExport(const rig::Clip& clip, std::string_view format, double units_per_metre, StoredAs stored);

}  // namespace geomocap::exporters
