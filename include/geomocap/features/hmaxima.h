// H-maxima of a circular 1D function: the noise filter of the geodesic distance function f(p)
// along the closed contour (thesis 2.3.3, eq 2.7; intensities 3.1).
//
// g = the reconstruction by dilation of f - H under f (an opening by reconstruction): every
// peak of f whose dynamics is below H is flattened into its surroundings, every other peak is
// lowered by H into a flat plateau. The regional maxima of g are the surviving peaks. The
// contour is closed, so the function is circular: plateaus and propagation wrap around.
#pragma once

#include <span>
#include <vector>

namespace geomocap::features {

struct CircularMaximum {
  int index = -1;        // middle of the flat zone, wrapping around (the crucial point)
  int flat_begin = -1;   // first index of the flat zone
  int flat_length = 0;   // samples in the flat zone
  float value = 0;       // g on the flat zone
  float intensity = 0;   // the smaller drop from `value` to the minimum of g between this
                         // maximum and each of its two neighbouring maxima (thesis 2.3.3)
};

// Reconstruction by dilation of `marker` under `mask` on a circle (both of the same size,
// marker <= mask). Exact in two linear passes seeded at the global minimum of `mask`, where
// no value can cross higher than the minimum itself. O(n).
void CircularReconstructionByDilation(std::span<const float> marker, std::span<const float> mask,
                                      std::vector<float>* out);

// g = reconstruction of f - h under f, then the regional maxima of g: maximal circular runs of
// equal value whose two neighbours are strictly lower. A function that is constant after
// filtering has no maximum (nothing sticks out). h >= 0. O(n).
void CircularHMaxima(std::span<const float> f, float h, std::vector<float>* g,
                     std::vector<float>* scratch, std::vector<CircularMaximum>* maxima);

}  // namespace geomocap::features
