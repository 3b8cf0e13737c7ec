// The one reader of user numbers (core/number.h): every class of bad text is an error naming
// the option and the range, and good text reads exactly.
#include "vapr/core/number.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "tests/support/config_error.h"
#include "vapr/core/error.h"

namespace vapr {
namespace {

using test::config_error_of;

TEST(Number, WholeNumbersReadExactlyIncludingSixtyFourBits) {
  EXPECT_EQ(parse_whole("--n", "12", 0, 100), 12);
  EXPECT_EQ(parse_whole("--n", "+7", 0, 100), 7);
  EXPECT_EQ(parse_whole("--n", "-3", -5, 5), -3);
  EXPECT_EQ(parse_whole("--n", "01000000000", 0, INT64_MAX), 1000000000);  // decimal, not octal
  EXPECT_EQ(parse_whole("--n", "9223372036854775807", 0, INT64_MAX), INT64_MAX);
}

TEST(Number, BadWholeNumbersNameTheOptionAndRange) {
  for (const char* text :
       {"", "abc", "1.5", "1e3", "0x10", "12abc", " 12", "nan", "4294967297", "-1", "99999999999999999999"})
    EXPECT_EQ(config_error_of([&] { parse_whole("--problems", text, 0, 4294967296 - 1); }),
              std::string("--problems ") + text + ": expected a whole number in [0, 4294967295]")
        << text;
}

TEST(Number, FiniteNumbersRejectNanInfAndOverflow) {
  EXPECT_DOUBLE_EQ(parse_finite("--x", "0.25", 0, 1), 0.25);
  EXPECT_DOUBLE_EQ(parse_finite("--x", "-1e-3", -1, 1), -1e-3);
  for (const char* text : {"nan", "inf", "-inf", "1e99999", "1e300", "-5", "", "1.0x", "0x1p3"})
    EXPECT_NE(config_error_of([&] {
                parse_finite("--sm-ops-per-value", text, 0, 1000);
              }).find(std::string("--sm-ops-per-value ") + text + ": expected a finite number in [0, 1000]"),
              std::string::npos)
        << text;
}

TEST(Number, FileValuesAreCheckedWithTheFieldNamed) {
  EXPECT_EQ(check_whole("f.json: inputs", 1024, 0, 4096), 1024);
  EXPECT_EQ(config_error_of([] { check_whole("f.json: inputs", -5, 0, 4096); }),
            "f.json: inputs: -5 is not a whole number in [0, 4096]");
  EXPECT_EQ(config_error_of([] { check_whole("f.json: inputs", 2.5, 0, 4096); }),
            "f.json: inputs: 2.5 is not a whole number in [0, 4096]");
  EXPECT_NE(config_error_of([] {
              check_finite("f.json: seconds", std::numeric_limits<double>::quiet_NaN(), 0, 1);
            }).find("f.json: seconds: nan is not a finite number"),
            std::string::npos);
}

}  // namespace
}  // namespace vapr
