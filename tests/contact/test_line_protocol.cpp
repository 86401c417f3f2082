#include "glassnav/contact/line_protocol.hpp"
#include "glassnav/error.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <string>

using namespace glassnav;

namespace {
std::vector<ContactSample> feedAll(LineParser& p, const std::string& bytes, double t = 0.0) {
  std::vector<ContactSample> out;
  p.feed(bytes.data(), bytes.size(), t, out);
  return out;
}
}  // namespace

TEST_CASE("counts become volts: 0 and full scale are the rails", "[contact][protocol]") {
  LineParser p;  // 12 bit, 3.3 V
  const auto s = feedAll(p, "0,4095\n2048 1\n");
  REQUIRE(s.size() == 2);
  CHECK(s[0].values[0] == 0.0);
  CHECK(s[0].values[1] == Approx(3.3).epsilon(1e-15));
  CHECK(s[1].values[0] == Approx(2048 * 3.3 / 4095.0).epsilon(1e-15));
  CHECK(s[1].values[1] == Approx(3.3 / 4095.0).epsilon(1e-15));

  LineProtocolConfig c;
  c.adc_bits = 10;
  c.reference_voltage = 5.0;
  c.modules = 1;
  LineParser p10(c);
  CHECK(feedAll(p10, "1023\n")[0].values[0] == Approx(5.0).epsilon(1e-15));
}

TEST_CASE("separators: commas, spaces, both; \\n and \\r\\n terminators", "[contact][protocol]") {
  LineParser p;
  const auto s = feedAll(p, "1,2\n3 4\r\n 5 , 6 \n7\t8\r\n9,  10\n");
  REQUIRE(s.size() == 5);
  for (std::size_t i = 0; i < s.size(); ++i) {
    CHECK(s[i].values[0] == p.toVolts(static_cast<int>(2 * i + 1)));
    CHECK(s[i].values[1] == p.toVolts(static_cast<int>(2 * i + 2)));
  }
  CHECK(p.skipped().total() == 0);
  CHECK(p.lines() == 5);
}

TEST_CASE("partial lines are buffered across reads, whatever the split", "[contact][protocol]") {
  const std::string bytes = "512,498\r\n17,4000\n0 0\n";
  for (std::size_t a = 0; a <= bytes.size(); ++a) {
    for (std::size_t b = a; b <= bytes.size(); b += 3) {
      LineParser p;
      std::vector<ContactSample> out;
      p.feed(bytes.data(), a, 1.0, out);
      p.feed(bytes.data() + a, b - a, 2.0, out);
      p.feed(bytes.data() + b, bytes.size() - b, 3.0, out);
      REQUIRE(out.size() == 3);
      CHECK(out[0].values[0] == p.toVolts(512));
      CHECK(out[1].values[1] == p.toVolts(4000));
      CHECK(out[2].values[0] == 0.0);
      CHECK(p.skipped().total() == 0);
    }
  }
}

TEST_CASE("samples are stamped with the time their line completed", "[contact][protocol]") {
  LineParser p;
  std::vector<ContactSample> out;
  const std::string a = "1,2\n3,", b = "4\n";
  p.feed(a.data(), a.size(), 0.5, out);
  p.feed(b.data(), b.size(), 0.75, out);
  REQUIRE(out.size() == 2);
  CHECK(out[0].t == 0.5);
  CHECK(out[1].t == 0.75);
}

TEST_CASE("malformed lines are counted by kind and yield no sample", "[contact][protocol]") {
  LineParser p;
  const std::string overlong(300, '1');
  const std::string bytes = std::string("hello\n") + "12,abc\n" + "1,2,3\n" + "7\n" + "5000,1\n" + "-1,5\n" +
                            std::string("\x00\xff\x01,2\n", 6) + overlong + "\n" + "\r\n" + "   \n" +
                            "1,,2\n" + "1,2,\n" + "12-3\n" + "1;2\n" + "100,200\n";
  const auto s = feedAll(p, bytes);
  REQUIRE(s.size() == 1);
  CHECK(s[0].values[0] == p.toVolts(100));
  const SkippedInput& k = p.skipped();
  CHECK(k.bad_token == 7);          // hello, 12,abc, binary, 1,,2, "1,2,", 12-3, 1;2
  CHECK(k.wrong_field_count == 2);  // 1,2,3 and 7
  CHECK(k.out_of_range == 2);       // 5000 > 4095, −1
  CHECK(k.overlong == 1);
  CHECK(k.empty == 2);
  CHECK(k.partial == 0);
  CHECK(p.lines() == 15);
  CHECK(k.total() + s.size() == p.lines());
}

TEST_CASE("line length limit applies without the terminator", "[contact][protocol]") {
  LineProtocolConfig c;
  c.max_line_length = 9;
  LineParser p(c);
  // "1234,4095" is exactly 9 bytes: accepted with \n and with \r\n; one more byte is too long.
  const auto s = feedAll(p, "1234,4095\n1234,4095\r\n1234, 4095\n");
  CHECK(s.size() == 2);
  CHECK(p.skipped().overlong == 1);
}

TEST_CASE("an overlong run without newline is bounded and counted once", "[contact][protocol]") {
  LineParser p;
  std::vector<ContactSample> out;
  const std::string junk(10000, 'x');
  for (int i = 0; i < 100; ++i) p.feed(junk.data(), junk.size(), 0.0, out);
  CHECK(out.empty());
  CHECK(p.skipped().overlong == 0);  // not finished yet
  const std::string rest = "\n1,2\n";
  p.feed(rest.data(), rest.size(), 0.0, out);
  CHECK(out.size() == 1);
  CHECK(p.skipped().overlong == 1);
}

TEST_CASE("resync drops the possibly partial first line", "[contact][protocol]") {
  LineParser p;
  p.resync();
  // We joined mid-line: "12,498" would be a bogus sample of the line "512,498".
  const auto s = feedAll(p, "12,498\n600,700\n");
  REQUIRE(s.size() == 1);
  CHECK(s[0].values[0] == p.toVolts(600));
  CHECK(p.skipped().partial == 1);
}

TEST_CASE("seeded random bytes never crash the parser nor produce a bogus sample", "[contact][protocol]") {
  const std::uint32_t seed = 20250101;
  INFO("seed " << seed);
  std::mt19937 rng(seed);
  std::string alphabet = "0123456789,, \t\r\n\n-+x";
  alphabet += '\0';
  alphabet += '\xff';
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1);
  std::uniform_int_distribution<std::size_t> len(1, 64);
  LineParser p;
  std::vector<ContactSample> out;
  std::uint64_t newlines = 0;
  for (int chunk = 0; chunk < 3000; ++chunk) {
    std::string bytes(len(rng), '\0');
    for (char& c : bytes) {
      c = alphabet[pick(rng)];
      newlines += c == '\n';
    }
    p.feed(bytes.data(), bytes.size(), 0.0, out);
  }
  CHECK(p.lines() == newlines);
  CHECK(p.skipped().total() + out.size() == p.lines());
  CHECK(out.size() > 0);
  for (const auto& s : out) {
    REQUIRE(s.values.size() == 2);
    for (double v : s.values) CHECK((v >= 0.0 && v <= 3.3 + 1e-12));
  }
}

TEST_CASE("parseCountLine reports the first problem", "[contact][protocol]") {
  std::vector<std::int64_t> c;
  CHECK(parseCountLine("1,2", 2, 4095, c) == LineError::None);
  CHECK(c == std::vector<std::int64_t>{1, 2});
  CHECK(parseCountLine("1,2\r", 2, 4095, c) == LineError::None);
  CHECK(parseCountLine("", 2, 4095, c) == LineError::Empty);
  CHECK(parseCountLine("1 2 3", 2, 4095, c) == LineError::WrongFieldCount);
  CHECK(parseCountLine("99999999999999999999,1", 2, 4095, c) == LineError::OutOfRange);
  CHECK(parseCountLine("4096,1", 2, 4095, c) == LineError::OutOfRange);
  CHECK(parseCountLine("+", 1, 4095, c) == LineError::BadToken);
}

TEST_CASE("LineProtocolConfig validation names the field and value", "[contact][protocol]") {
  LineProtocolConfig c;
  c.modules = 0;
  CHECK_THROWS_WITH(c.validate(), "LineProtocolConfig.modules must be in [1, 16] (got 0)");
  c = {};
  c.adc_bits = 32;
  CHECK_THROWS_WITH(LineParser(c), "LineProtocolConfig.adc_bits must be in [1, 24] bit (got 32)");
  c = {};
  c.reference_voltage = -1;
  CHECK_THROWS_WITH(c.validate(), "LineProtocolConfig.reference_voltage must be > 0 V (got -1)");
}
