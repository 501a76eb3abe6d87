// Structs read and written through one field list: the round trip, and strict reading that
// names the bad field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "seil/data/json_fields.h"

namespace seil {
namespace {

struct Inner {
  std::uint64_t seed = 0;
  double rate = 0.0;
};
struct Outer {
  std::string name = "default";
  int count = 7;
  bool flag = false;
  std::optional<double> last;
  std::vector<Inner> items;
  Inner one;
};
template <class F>
void fields(Inner& s, F&& f) {
  f("seed", s.seed);
  f("rate", s.rate, 0.0, 1.0);
}
template <class F>
void fields(Outer& s, F&& f) {
  f("name", s.name);
  f("count", s.count, 0, 100);
  f("flag", s.flag);
  f("last", s.last);
  f("items", s.items);
  f("one", s.one);
}
SEIL_JSON_FIELDS(Outer)

std::string error_of(const nlohmann::json& j) {
  try {
    data::parse_fields<Outer>(j, "F");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(JsonFields, RoundTripKeepsEveryFieldAndNullForAnEmptyOptional) {
  Outer o;
  o.name = "x";
  o.count = 3;
  o.flag = true;
  o.items = {{1, 0.25}, {std::numeric_limits<std::uint64_t>::max(), 1.0}};
  o.one = {5, 0.5};
  const nlohmann::json j = o;
  EXPECT_TRUE(j["last"].is_null());
  EXPECT_EQ(j["items"][1]["seed"].get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  const Outer back = data::parse_fields<Outer>(j, "F");
  EXPECT_EQ(back.name, "x");
  EXPECT_EQ(back.count, 3);
  EXPECT_TRUE(back.flag);
  EXPECT_FALSE(back.last.has_value());
  ASSERT_EQ(back.items.size(), 2u);
  EXPECT_EQ(back.items[1].seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(back.items[0].rate, 0.25);
  EXPECT_EQ(back.one.seed, 5u);
  o.last = 0.75;
  EXPECT_EQ(data::parse_fields<Outer>(nlohmann::json(o), "F").last, 0.75);
  EXPECT_EQ(data::field_names<Outer>(), (std::vector<std::string>{"count", "flag", "items", "last", "name", "one"}));
}

TEST(JsonFields, MissingKeysKeepTheirDefaultsAndUnknownKeysAreIgnored) {
  const Outer o = data::parse_fields<Outer>(nlohmann::json{{"count", 2}, {"other", "x"}}, "F");
  EXPECT_EQ(o.count, 2);
  EXPECT_EQ(o.name, "default");
  EXPECT_TRUE(o.items.empty());
}

TEST(JsonFields, BadValuesNameTheirFieldWhereNlohmannWouldConvertSilently) {
  EXPECT_EQ(error_of(nlohmann::json{{"count", 1.5}}), "F: field 'count': expected an integer from 0 to 100, got 1.5");
  EXPECT_EQ(error_of(nlohmann::json{{"count", 101}}), "F: field 'count': expected an integer from 0 to 100, got 101");
  EXPECT_EQ(error_of(nlohmann::json{{"count", "2"}}), "F: field 'count': expected an integer from 0 to 100, got \"2\"");
  EXPECT_EQ(error_of(nlohmann::json{{"name", 3}}), "F: field 'name': expected a string, got 3");
  EXPECT_EQ(error_of(nlohmann::json{{"flag", 1}}), "F: field 'flag': expected true or false, got 1");
  EXPECT_EQ(error_of(nlohmann::json{{"items", {{{"seed", -1}}}}}),
            "F: field 'items/0/seed': expected an integer from 0 to 18446744073709551615, got -1");
  EXPECT_EQ(error_of(nlohmann::json{{"one", {{"rate", 2.0}}}}),
            "F: field 'one/rate': expected a number from 0 to 1, got 2.0");
  EXPECT_EQ(error_of(nlohmann::json{{"last", std::nan("")}}), "F: field 'last': expected a finite number, got nan");
  EXPECT_EQ(error_of(nlohmann::json{{"items", 3}}), "F: field 'items': expected an array, got number");
  EXPECT_EQ(error_of(nlohmann::json::array()), "F: expected an object, got array");
  EXPECT_EQ(error_of(nlohmann::json{{"items", {{{"seed", 1.5}}}}}),
            "F: field 'items/0/seed': expected an integer from 0 to 18446744073709551615, got 1.5");
}

TEST(JsonFields, AHugeWrongValueIsShownCutWithItsLength) {
  const std::string big(100000, 'x');
  const std::string message = error_of(nlohmann::json{{"count", big}});
  EXPECT_EQ(message, "F: field 'count': expected an integer from 0 to 100, got \"" + std::string(79, 'x') +
                         "... (100002 characters in all)");
  // A value a little over the cut is shown whole; one that is cut is never cut inside a character.
  EXPECT_EQ(data::json_excerpt(std::string(100, 'y')), "\"" + std::string(100, 'y') + "\"");
  std::string accents;
  for (int i = 0; i < 100; ++i) accents += "\xc3\xa9";  // é, two bytes each
  const std::string cut = data::json_excerpt(accents);
  EXPECT_EQ(cut.substr(0, cut.find("...")), "\"" + accents.substr(0, 78));
  EXPECT_EQ(data::json_excerpt(std::numeric_limits<double>::infinity()), "inf");
  // A string that is not UTF-8 is shown with a replacement character, not thrown on.
  EXPECT_EQ(data::json_excerpt(std::string("a\xff")), "\"a\xef\xbf\xbd\"");
}

// Keys are cut as values are: a program can write a key of megabytes as easily as a value.
TEST(JsonFields, AHugeUnknownKeyIsNamedCutWithItsLength) {
  EXPECT_EQ(data::text_excerpt(std::string(120, 'k')), std::string(120, 'k'));
  EXPECT_EQ(data::text_excerpt(std::string(100000, 'k')), std::string(80, 'k') + "... (100000 characters in all)");
  const nlohmann::json j = {{std::string(100000, 'k'), 1}};
  std::string message;
  try {
    data::check_keys(j, "F", "cameras/0/", {"fx"}, {});
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_EQ(message, "F: field 'cameras/0/" + std::string(80, 'k') +
                         "... (100000 characters in all)': not a key of this file's format");
}

}  // namespace
}  // namespace seil
