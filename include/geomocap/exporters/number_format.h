// Numbers in text files, without the locale: what the BVH and CSV writers share.
#pragma once

#include <charconv>
#include <string>
#include <system_error>

namespace geomocap::exporters {

// Appends `v` in fixed notation with `decimals` digits after the point (0..17). The buffer
// holds the longest finite double (309 digits before the point), so a huge value read from a
// file prints in full instead of being cut short; should to_chars still refuse, the value is
// written in its shortest exact form rather than lost.
inline void AppendFixed(double v, int decimals, std::string* out) {
  char buf[352];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc{}) r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

}  // namespace geomocap::exporters
