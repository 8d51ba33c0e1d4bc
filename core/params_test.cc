#include "core/params.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>

#include "core/error.h"

namespace thirdeye {
namespace {

TEST(ParamValueToString, KeepsTheSixDigitFormAndAddsDigitsOnlyWhereNeeded) {
  // Values that 6 significant digits hold print exactly as ostream (%g) did,
  // so the job keys built from them do not change.
  for (double x : {0.0, -0.0, 1.0, 0.5, 8.0, 0.1, 1e-05, 0.0001, 123456.0, 1e+06, 2.5e-07, -3.25,
                   1e+100, 0.333333}) {
    std::ostringstream old;
    old << x;
    EXPECT_EQ(ParamValueToString(x), old.str()) << x;
  }
  // Values that need more digits get the fewest that read back as the value.
  EXPECT_EQ(ParamValueToString(0.1234567), "0.1234567");
  EXPECT_EQ(ParamValueToString(8.0000001), "8.0000001");
  EXPECT_EQ(ParamValueToString(1234567.0), "1234567");
  EXPECT_EQ(ParamValueToString(1.0 / 3), "0.3333333333333333");
  for (double x : {0.1234567, 8.0000001, 8.0000002, 1.0 / 3, 2.0 / 3, 1e-7 / 3, 6.02214076e23})
    EXPECT_EQ(std::stod(ParamValueToString(x)), x) << ParamValueToString(x);
  EXPECT_NE(ParamValueToString(8.0000001), ParamValueToString(8.0000002));
  // Integers, booleans and strings as they are.
  EXPECT_EQ(ParamValueToString(int64_t{1234567}), "1234567");
  EXPECT_EQ(ParamValueToString(true), "true");
  EXPECT_EQ(ParamValueToString(std::string("census")), "census");
}

// A parameter added later is left out of the text (and so of job keys) only
// while it keeps its default.
TEST(ParamSet, AParameterOmittedAtDefaultAppearsOnceSet) {
  ParamSet p({ParamSpec::Int("window", 9, "side"),
              ParamSpec::Double("band", 0, "added later").OmittedAtDefault()});
  EXPECT_EQ(p.ToString(), "window=9");
  p.Set("band", "2");
  EXPECT_EQ(p.ToString(), "window=9 band=2");
  p.Set("band", "0");
  EXPECT_EQ(p.ToString(), "window=9");
}

TEST(ParamSet, UnknownParameterNamesTheNearestOne) {
  ParamSet params({ParamSpec::Int("window", 5, "window side", 1, 99),
                   ParamSpec::Double("tolerance", 8, "tolerance", 0, 255)});
  try {
    params.Set("windw", "3", "sad");
    FAIL() << "an unknown parameter must be rejected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'window'?"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace thirdeye
