// The JSON writer (jobrunner/io/json_writer.hpp) read back by an
// independent parser (nlohmann-json): every string, whatever bytes it holds
// below 0x80 and UTF-8 above, comes back unchanged, keys too; every finite
// double comes back bit for bit (17 significant digits; -0 as 0); integers
// exactly; NaN and infinities, which JSON cannot hold, are written as null.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "io/json_writer.hpp"

namespace rodflow::jobrunner {
namespace {

using nlohmann::json;

TEST(JsonWriter, EveryAsciiCharacterAndUtf8RoundTrips) {
  std::string all;
  for (int c = 1; c < 0x80; ++c) all += static_cast<char>(c);
  const std::vector<std::string> strings = {
      all, "", "\"", "\\", "a\"b\\c\nd\te\r\x01\x1f\x7f", "\xc3\xa9\xe4\xb8\xad\xf0\x9f\x98\x80"};
  for (const auto& s : strings) {
    EXPECT_EQ(json::parse(json_escape(s)).get<std::string>(), s);
    const json o = json::parse(JsonObject().string(s, s).str());
    ASSERT_EQ(o.size(), 1u);
    EXPECT_EQ(o.begin().key(), s);
    EXPECT_EQ(o.begin().value().get<std::string>(), s);
  }
  // What JSON requires escaped (quote, backslash, controls) never appears raw.
  const std::string e = json_escape(all);
  for (std::size_t k = 1; k + 1 < e.size(); ++k)
    EXPECT_GE(static_cast<unsigned char>(e[k]), 0x20u) << "raw control at " << k;
}

// Bit for bit, but for the sign of zero: -0.0 is written "-0", which
// nlohmann-json (as most readers) takes for the integer 0.
bool same_bits(double a, double b) {
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the same bits is the point
  return std::memcmp(&a, &b, sizeof a) == 0 || (a == 0.0 && b == 0.0);
}

TEST(JsonWriter, EveryFiniteDoubleRoundTripsBitForBit) {
  std::vector<double> xs = {0.0,
                            -0.0,
                            0.1,
                            1.0 / 3.0,
                            -2.5e17,
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::lowest(),
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::denorm_min(),
                            std::nextafter(1.0, 2.0)};
  std::mt19937_64 rng(5);
  for (int k = 0; k < 2000; ++k) {
    double x;
    do {
      const std::uint64_t bits = rng();
      std::memcpy(&x, &bits, sizeof x);
    } while (!std::isfinite(x));
    xs.push_back(x);
  }
  for (const double x : xs) {
    const double back = json::parse(json_number(x)).get<double>();
    EXPECT_TRUE(same_bits(back, x)) << json_number(x);
  }
  // An array of them, in an object beside an integer.
  const std::vector<double> some(xs.begin(), xs.begin() + 10);
  const json o = json::parse(JsonObject()
                                 .array("a", some)
                                 .integer("i", std::numeric_limits<long long>::min())
                                 .integer("j", std::numeric_limits<long long>::max())
                                 .number("x", 0.1)
                                 .str());
  ASSERT_EQ(o.at("a").size(), some.size());
  for (std::size_t k = 0; k < some.size(); ++k)
    EXPECT_TRUE(same_bits(o.at("a")[k].get<double>(), some[k])) << k;
  EXPECT_EQ(o.at("i").get<long long>(), std::numeric_limits<long long>::min());
  EXPECT_EQ(o.at("j").get<long long>(), std::numeric_limits<long long>::max());
  EXPECT_EQ(o.at("x").get<double>(), 0.1);
}

TEST(JsonWriter, NonFiniteNumbersAreNull) {
  for (const double x : {std::nan(""), std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(json_number(x), "null");
    const json o = json::parse(JsonObject().number("x", x).array("a", {1.0, x}).str());
    EXPECT_TRUE(o.at("x").is_null());
    EXPECT_TRUE(o.at("a")[1].is_null());
  }
}

// Keys in the order given, even repeated: the writer is no map.
TEST(JsonWriter, KeysKeepTheirOrder) {
  const std::string s = JsonObject().integer("b", 1).integer("a", 2).integer("c", 3).str();
  EXPECT_LT(s.find("\"b\""), s.find("\"a\""));
  EXPECT_LT(s.find("\"a\""), s.find("\"c\""));
  EXPECT_EQ(json::parse(s), json::parse(R"({"a": 2, "b": 1, "c": 3})"));
}

}  // namespace
}  // namespace rodflow::jobrunner
