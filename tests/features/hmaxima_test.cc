#include "geomocap/features/hmaxima.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

namespace geomocap::features {
namespace {

// Reconstruction by iterating elementary geodesic dilations on the circle until idempotence:
// slow and obviously right, the reference for the two-pass algorithm.
std::vector<float> NaiveReconstruction(const std::vector<float>& marker, const std::vector<float>& mask) {
  std::vector<float> g = marker, next(g.size());
  const size_t n = g.size();
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < n; ++i) {
      const float m = std::max({g[i], g[(i + 1) % n], g[(i + n - 1) % n]});
      next[i] = std::min(m, mask[i]);
      changed |= next[i] != g[i];
    }
    g.swap(next);
  }
  return g;
}

struct Result {
  std::vector<float> g;
  std::vector<CircularMaximum> maxima;
};

Result HMax(const std::vector<float>& f, float h) {
  Result r;
  std::vector<float> scratch;
  CircularHMaxima(f, h, &r.g, &scratch, &r.maxima);
  return r;
}

TEST(CircularReconstruction, MatchesNaiveIterationOnRandomFunctions) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> value(0, 30);
  for (int t = 0; t < 300; ++t) {
    const size_t n = 1 + static_cast<size_t>(t % 40);
    std::vector<float> f(n), marker(n);
    std::uniform_int_distribution<int> hd(0, 12);
    const float h = static_cast<float>(hd(rng));
    for (size_t i = 0; i < n; ++i) {
      f[i] = static_cast<float>(value(rng));
      marker[i] = f[i] - h;
    }
    std::vector<float> g;
    CircularReconstructionByDilation(marker, f, &g);
    ASSERT_EQ(g, NaiveReconstruction(marker, f)) << "trial " << t;
  }
}

TEST(CircularHMaxima, FlatZoneMiddleAndIntensity) {
  //                       0  1  2  3  4  5  6  7  8  9
  const std::vector<float> f{0, 1, 5, 9, 9, 9, 4, 2, 6, 2};
  const Result r = HMax(f, 1);
  ASSERT_EQ(r.maxima.size(), 2u);
  // Peak 9 (flat 3..5, lowered to 8) and peak 6 (lowered to 5).
  EXPECT_EQ(r.maxima[0].index, 4);
  EXPECT_EQ(r.maxima[0].flat_begin, 3);
  EXPECT_EQ(r.maxima[0].flat_length, 3);
  EXPECT_EQ(r.maxima[0].value, 8);
  EXPECT_EQ(r.maxima[1].index, 8);
  // Intensities: the smaller drop to the two surrounding minima of g (2 and 0 around the
  // first: drop to 2 is 6; 2 and 0 around the second: drop to 2 is 3).
  EXPECT_EQ(r.maxima[0].intensity, 6);
  EXPECT_EQ(r.maxima[1].intensity, 3);
}

TEST(CircularHMaxima, PeaksBelowHDisappear) {
  const std::vector<float> f{0, 10, 0, 3, 0, 10, 0, 1};
  EXPECT_EQ(HMax(f, 0.5f).maxima.size(), 4u);
  EXPECT_EQ(HMax(f, 2.f).maxima.size(), 3u);  // the 1 goes
  EXPECT_EQ(HMax(f, 5.f).maxima.size(), 2u);  // the 3 goes
  EXPECT_EQ(HMax(f, 11.f).maxima.size(), 0u);  // everything is flat
}

TEST(CircularHMaxima, PlateauAcrossTheWrapAround) {
  // The maximum's flat zone is indices 8, 9, 0, 1, 2: its middle is 0.
  const std::vector<float> f{7, 7, 7, 3, 1, 0, 1, 3, 7, 7};
  const Result r = HMax(f, 1);
  ASSERT_EQ(r.maxima.size(), 1u);
  EXPECT_EQ(r.maxima[0].flat_begin, 8);
  EXPECT_EQ(r.maxima[0].flat_length, 5);
  EXPECT_EQ(r.maxima[0].index, 0);
  EXPECT_EQ(r.maxima[0].intensity, 6);  // one maximum: both sides fall to the same minimum
}

TEST(CircularHMaxima, PeakAtIndexZeroAndLastIndex) {
  const std::vector<float> a{9, 1, 2, 1, 0, 1};
  const Result ra = HMax(a, 0.5f);
  ASSERT_EQ(ra.maxima.size(), 2u);
  EXPECT_EQ(ra.maxima[0].index, 0);
  const std::vector<float> b{1, 2, 1, 0, 1, 9};
  const Result rb = HMax(b, 0.5f);
  ASSERT_EQ(rb.maxima.size(), 2u);
  EXPECT_EQ(rb.maxima[1].index, 5);
}

TEST(CircularHMaxima, ConstantAndTinyFunctionsHaveNoMaximum) {
  EXPECT_TRUE(HMax({}, 1).maxima.empty());
  EXPECT_TRUE(HMax({4}, 1).maxima.empty());
  EXPECT_TRUE(HMax({4, 4, 4, 4}, 0).maxima.empty());
}

// Against a brute force over every flat zone of the naive reconstruction.
TEST(CircularHMaxima, MaximaMatchBruteForce) {
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> value(0, 20);
  for (int t = 0; t < 300; ++t) {
    const size_t n = 2 + static_cast<size_t>(t % 30);
    std::vector<float> f(n), marker(n);
    for (size_t i = 0; i < n; ++i) f[i] = static_cast<float>(value(rng));
    const float h = static_cast<float>(t % 7);
    for (size_t i = 0; i < n; ++i) marker[i] = f[i] - h;
    const std::vector<float> g = NaiveReconstruction(marker, f);
    // A sample belongs to a regional maximum when walking along equal values both ways
    // meets strictly lower values first.
    std::vector<int> expected_members;
    for (size_t i = 0; i < n; ++i) {
      bool all_equal = true, is_max = true;
      for (int dir : {1, -1}) {
        size_t j = i;
        for (size_t step = 0; step < n; ++step) {
          j = (j + n + static_cast<size_t>(dir)) % n;
          if (g[j] != g[i]) {
            all_equal = false;
            if (g[j] > g[i]) is_max = false;
            break;
          }
        }
      }
      if (is_max && !all_equal) expected_members.push_back(static_cast<int>(i));
    }
    const Result r = HMax(f, h);
    std::vector<int> members;
    for (const CircularMaximum& m : r.maxima) {
      for (int k = 0; k < m.flat_length; ++k) members.push_back((m.flat_begin + k) % static_cast<int>(n));
      EXPECT_GE(m.intensity, 0) << "trial " << t;
    }
    std::sort(members.begin(), members.end());
    ASSERT_EQ(members, expected_members) << "trial " << t;
  }
}

}  // namespace
}  // namespace geomocap::features
