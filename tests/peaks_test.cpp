#include "compute/peaks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace handrig {
namespace {

TEST(Peaks, FiveFingerEnvelopeGivesFiveProminentPeaks) {
  // Five bumps of different heights on a baseline, with noise and a gap of missing samples.
  std::vector<float> y(600);
  std::vector<uint8_t> valid(600, 1);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.f, 0.2f);
  const float centres[5] = {80, 200, 300, 400, 500}, heights[5] = {30, 45, 50, 46, 35};
  for (size_t i = 0; i < y.size(); ++i) {
    float v = 60;
    for (int f = 0; f < 5; ++f) v = std::max(v, 60 + heights[f] * std::exp(-std::pow((i - centres[f]) / 18.f, 2.f)));
    y[i] = v + noise(rng);
  }
  for (size_t i = 340; i < 350; ++i) valid[i] = 0;
  std::vector<uint8_t> ok;
  const auto s = SmoothMissing(y, valid, 3.0f, false, &ok);
  const auto peaks = FindPeaks(s, ok, false);
  ASSERT_GE(peaks.size(), 5u);
  std::vector<size_t> top;
  for (int k = 0; k < 5; ++k) top.push_back(peaks[k].index);
  std::sort(top.begin(), top.end());
  for (int f = 0; f < 5; ++f) EXPECT_NEAR(static_cast<float>(top[f]), centres[f], 3.0f);
  // Everything after the fifth is noise: far less prominent.
  if (peaks.size() > 5) {
    EXPECT_LT(peaks[5].prominence, 0.1f * peaks[4].prominence);
  }
  // The valley between the second and third bump is at their midpoint.
  const size_t v = ArgMinBetween(s, ok, top[1], top[2], false);
  EXPECT_NEAR(static_cast<float>(v), 250.f, 6.f);
}

TEST(Peaks, ProminenceIsHeightAboveTheHigherBase) {
  const std::vector<float> y = {0, 5, 1, 3, 2, 10, 0};
  const std::vector<uint8_t> valid(y.size(), 1);
  const auto peaks = FindPeaks(y, valid, false);
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_EQ(peaks[0].index, 5u);
  EXPECT_FLOAT_EQ(peaks[0].prominence, 10.f);
  EXPECT_EQ(peaks[1].index, 1u);
  EXPECT_FLOAT_EQ(peaks[1].prominence, 4.f);  // the left runs off the end: the right base (1) counts
  EXPECT_EQ(peaks[2].index, 3u);
  EXPECT_FLOAT_EQ(peaks[2].prominence, 1.f);
}

TEST(Peaks, AnOpenSignalsEndIsAPeakWhenItFallsAway) {
  // The outermost fingertip ends the Hand boundary: 9 at the start, falling, then a higher peak.
  const std::vector<float> y = {9, 7, 4, 2, 5, 12, 3};
  const std::vector<uint8_t> valid(y.size(), 1);
  const auto peaks = FindPeaks(y, valid, false);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_EQ(peaks[0].index, 5u);
  EXPECT_EQ(peaks[1].index, 0u);
  EXPECT_FLOAT_EQ(peaks[1].prominence, 7.f);  // down to the valley (2) before the higher peak
}

TEST(Peaks, CircularSignalsWrap) {
  std::vector<float> y(100, 0.f);
  y[99] = 5;
  y[0] = 4;
  y[50] = 3;
  const std::vector<uint8_t> valid(y.size(), 1);
  const auto peaks = FindPeaks(y, valid, true);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_EQ(peaks[0].index, 99u);
  EXPECT_EQ(peaks[1].index, 50u);
  EXPECT_EQ(ArgMinBetween(y, valid, 99, 2, true), 1u);
}

}  // namespace
}  // namespace handrig
