#include "geomocap/features/hmaxima.h"

#include <algorithm>
#include <cassert>

namespace geomocap::features {
namespace {

size_t Idx(int i) { return static_cast<size_t>(i); }

}  // namespace

void CircularReconstructionByDilation(std::span<const float> marker, std::span<const float> mask,
                                      std::vector<float>* out) {
  assert(marker.size() == mask.size());
  const int n = static_cast<int>(mask.size());
  out->resize(Idx(n));
  if (n == 0) return;
  int k = 0;
  float marker_max = marker[0];
  for (int i = 1; i < n; ++i) {
    if (mask[Idx(i)] < mask[Idx(k)]) k = i;
    marker_max = std::max(marker_max, marker[Idx(i)]);
  }
  std::vector<float>& g = *out;
  // Any value reaching the global minimum of the mask is clipped to it; so the value there is
  // known before propagation, and the circle can be cut open at k.
  g[Idx(k)] = std::min(mask[Idx(k)], marker_max);
  float carry = g[Idx(k)];
  for (int s = 1; s < n; ++s) {  // forward, away from k
    const int i = (k + s) % n;
    carry = std::min(mask[Idx(i)], std::max(marker[Idx(i)], carry));
    g[Idx(i)] = carry;
  }
  carry = g[Idx(k)];
  for (int s = n - 1; s >= 1; --s) {  // backward, towards k from the other side
    const int i = (k + s) % n;
    carry = std::min(mask[Idx(i)], std::max(g[Idx(i)], carry));
    g[Idx(i)] = carry;
  }
}

void CircularHMaxima(std::span<const float> f, float h, std::vector<float>* g,
                     std::vector<float>* scratch, std::vector<CircularMaximum>* maxima) {
  maxima->clear();
  const int n = static_cast<int>(f.size());
  scratch->resize(Idx(n));
  for (int i = 0; i < n; ++i) (*scratch)[Idx(i)] = f[Idx(i)] - h;
  CircularReconstructionByDilation(*scratch, f, g);
  if (n < 2) return;
  const std::vector<float>& v = *g;

  // Start scanning just after a position where the value changes, so that no flat zone is
  // split by the wrap-around. If there is none, g is constant: no maximum.
  int start = -1;
  for (int i = 0; i < n; ++i) {
    if (v[Idx(i)] != v[Idx((i + n - 1) % n)]) {
      start = i;
      break;
    }
  }
  if (start < 0) return;

  // Walk the flat zones once; a zone is a maximum when both neighbouring zones are lower.
  int s = 0;
  while (s < n) {
    const int begin = (start + s) % n;
    int len = 1;
    while (s + len < n && v[Idx((begin + len) % n)] == v[Idx(begin)]) ++len;
    const float before = v[Idx((begin + n - 1) % n)];
    const float after = v[Idx((begin + len) % n)];
    if (before < v[Idx(begin)] && after < v[Idx(begin)]) {
      CircularMaximum m;
      m.flat_begin = begin;
      m.flat_length = len;
      m.index = (begin + (len - 1) / 2) % n;
      m.value = v[Idx(begin)];
      maxima->push_back(m);
    }
    s += len;
  }

  // Intensity: the minimum of g on each arc between consecutive maxima is their shared
  // surrounding minimum. One pass over the arcs in circular order.
  const int m = static_cast<int>(maxima->size());
  if (m == 0) return;
  scratch->resize(Idx(m));  // arc_min[i]: minimum between maximum i and maximum i + 1
  for (int i = 0; i < m; ++i) {
    const CircularMaximum& a = (*maxima)[Idx(i)];
    const CircularMaximum& b = (*maxima)[Idx((i + 1) % m)];
    const int from = a.flat_begin + a.flat_length;  // first sample after a's plateau
    int span = (b.flat_begin - from + n) % n;       // samples strictly between the plateaus
    if (m == 1) span = n - a.flat_length;
    float lo = v[Idx(from % n)];
    for (int t = 0; t < span; ++t) lo = std::min(lo, v[Idx((from + t) % n)]);
    (*scratch)[Idx(i)] = lo;
  }
  for (int i = 0; i < m; ++i) {
    CircularMaximum& a = (*maxima)[Idx(i)];
    const float left = (*scratch)[Idx((i + m - 1) % m)];
    const float right = (*scratch)[Idx(i)];
    a.intensity = a.value - std::max(left, right);
  }
}

}  // namespace geomocap::features
