// FormatG writes what printf's %.<digits>g writes, byte for byte: results
// files (episodes.csv, job files) keep their text while it formats 3-4x faster.
#include "symx/common/text_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

namespace symx {
namespace {

std::string Printf(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, value);
  return buf;
}

TEST(FormatG, IsPrintfsTextForEveryDigitCount) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 3.0);
  std::uniform_int_distribution<int> exponent(-320, 300);
  const double special[] = {0.0, -0.0, 1.0, -1.0, 0.1, 0.5, 100.0, 1e15, 1e16, 1e17, 123456789.0,
                            9.9999999999999995e-5, 0.0001, 5e-324, std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(), 2.5, 0.125, 1e-5, 999999.5};
  for (int digits = 1; digits <= 17; ++digits) {
    for (const double v : special) {
      ASSERT_EQ(FormatG(v, digits), Printf(v, digits)) << v << " at " << digits;
      ASSERT_EQ(FormatG(-v, digits), Printf(-v, digits)) << -v << " at " << digits;
    }
    for (int i = 0; i < 20000; ++i) {
      const double v = normal(rng) * std::pow(10.0, i % 2 ? exponent(rng) : exponent(rng) / 40);
      ASSERT_EQ(FormatG(v, digits), Printf(v, digits)) << v << " at " << digits;
    }
  }
}

TEST(FormatG, NanAndInfinitiesKeepPrintfsSpelling) {
  for (const double v : {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(FormatG(v, 9), Printf(v, 9));
  }
  EXPECT_EQ(JsonNumber(std::nan("")), "null");
  EXPECT_EQ(JsonNumber(0.1), "0.1");
  EXPECT_EQ(JsonNumber(1.0 / 3.0), "0.3333333333");
}

}  // namespace
}  // namespace symx
