// setup_detail::round_half_away (hwmodel/setup.h), the rounding of the snap and of the depth
// plane's integers, against std::llround (C's round-half-away-from-zero, an independent
// implementation): the halves and their neighbours at every magnitude where a double still has a
// fraction, the integers around 2^52 and 2^53 where x + 0.5 would round to even, and random
// doubles of every exponent up to 2^62.
#include "hwmodel/setup.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace {

using logpsm::hw::setup_detail::round_half_away;

// Fails with the value's bits on the first disagreement (of x and -x).
bool agrees(double x) {
  for (const double v : {x, -x}) {
    const long long want = std::llround(v);
    const int64_t got = round_half_away(v);
    if (got != want) {
      ADD_FAILURE() << "round_half_away(" << std::hexfloat << v << ") = " << std::dec << got
                    << ", llround = " << want;
      return false;
    }
  }
  return true;
}

TEST(SetupRounding, HalvesAndTheirNeighboursRoundAwayFromZero) {
  const double inf = std::numeric_limits<double>::infinity();
  // The classic failures of floor(x + 0.5): the largest double below 1/2, and odd integers
  // above 2^52 (x + 0.5 is a tie there and rounds to even).
  ASSERT_EQ(round_half_away(0.49999999999999994), 0);
  ASSERT_EQ(round_half_away(-0.49999999999999994), 0);
  ASSERT_EQ(round_half_away(0.5), 1);
  ASSERT_EQ(round_half_away(-0.5), -1);
  ASSERT_EQ(round_half_away(4503599627370497.0), 4503599627370497);  // 2^52 + 1
  ASSERT_TRUE(agrees(0.0));
  ASSERT_TRUE(agrees(std::numeric_limits<double>::denorm_min()));
  for (int e = -60; e <= 61; ++e) {
    // n + 1/2 for n = 2^e (and the neighbours of 2^e itself), for every e where it has a fraction.
    const double n = std::ldexp(1.0, e);
    for (const double base : {n, std::floor(n) + 0.5, std::floor(n) + 1.5, std::floor(n) - 0.5}) {
      double x = base;
      for (int k = 0; k < 4; ++k) x = std::nextafter(x, -inf);
      for (int k = 0; k < 9; ++k, x = std::nextafter(x, inf)) ASSERT_TRUE(agrees(x));
    }
  }
  for (double n = 0; n < 3000; n += 1) {  // the small halves, where most snapped values fall
    ASSERT_TRUE(agrees(n + 0.5));
    ASSERT_TRUE(agrees(std::nextafter(n + 0.5, 0.0)));
    ASSERT_TRUE(agrees(std::nextafter(n + 0.5, inf)));
  }
}

TEST(SetupRounding, RandomDoublesOfEveryExponentMatchLlround) {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> mantissa(1.0, 2.0);
  std::uniform_int_distribution<int> exponent(-30, 61);  // |x| < 2^62: the depth plane's range
  for (int trial = 0; trial < 1000000; ++trial) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    ASSERT_TRUE(agrees(x)) << "trial " << trial;
  }
}

}  // namespace
