#include "vision/targets/ring_code.hpp"

#include <catch2/catch.hpp>

#include <bitset>

using namespace stewart::vision::targets;

TEST_CASE("Schneider codebook sizes and first IDs follow the public convention") {
  CHECK(RingCodebook(14, RingScheme::Schneider).size() == 516);
  CHECK(RingCodebook(12, RingScheme::Schneider).size() == 147);
  CHECK(RingCodebook(8, RingScheme::Schneider).size() == 13);
  const RingCodebook b14(14, RingScheme::Schneider);
  CHECK(b14.codeOf(1).value() == 129u);
  CHECK(b14.idOf(129).value() == 1);
  CHECK_FALSE(b14.codeOf(0));
  CHECK_FALSE(b14.codeOf(517));
}

TEST_CASE("every Schneider code satisfies the validity rules and IDs are ranks") {
  for (const int n : {8, 10, 12, 14, 16}) {
    const RingCodebook b(n, RingScheme::Schneider);
    REQUIRE(b.size() > 0);
    std::uint32_t prev = 0;
    for (int id = 1; id <= b.size(); ++id) {
      const std::uint32_t c = b.codeOf(id).value();
      CHECK(c > prev);
      prev = c;
      CHECK(smallestRotation(c, n) == c);
      CHECK(std::bitset<32>(c).count() % 2 == 0);
      bool opposite = false;
      for (int k = 0; k < n / 2; ++k) opposite |= ((c >> k) & 1u) && ((c >> (k + n / 2)) & 1u);
      CHECK(opposite);
      CHECK(b.idOf(c).value() == id);
    }
  }
}

TEST_CASE("invalid codes are rejected, not rounded") {
  const RingCodebook b(14, RingScheme::Schneider);
  CHECK_FALSE(b.idOf(0));
  CHECK_FALSE(b.idOf((1u << 14) - 1));
  CHECK_FALSE(b.idOf(0b11));        // not opposite
  CHECK_FALSE(b.idOf(0b10000011));  // odd number of ones
  CHECK_FALSE(b.idOf(258));         // 129 << 1 is a rotation, not the smallest
  CHECK_FALSE(isSupportedBits(9));
  CHECK_FALSE(isSupportedBits(18));
  CHECK(RingCodebook(9, RingScheme::Schneider).size() == 0);
}

TEST_CASE("segment order: Schneider carries bit N-1-k on segment k, CCTDecode bit k") {
  const RingCodebook s(12, RingScheme::Schneider), c(12, RingScheme::CctDecode);
  // code 0b000000000011: Schneider segments 10 and 11, CCTDecode segments 0 and 1
  CHECK(s.segmentsOf(0b11) == ((1u << 10) | (1u << 11)));
  CHECK(c.segmentsOf(0b11) == 0b11u);
  for (const RingCodebook* b : {&s, &c})
    for (const std::uint32_t code : b->codes()) {
      const std::uint32_t seg = b->segmentsOf(code);
      // any starting segment reads back the same code
      for (int rot = 0; rot < 12; ++rot) {
        const std::uint32_t r = ((seg >> rot) | (seg << (12 - rot))) & 0xFFFu;
        CHECK(smallestRotation(b->wordOf(r), 12) == code);
      }
    }
  CHECK(c.idOf(5).value() == 5);
  CHECK(c.size() == 352 - 2);  // binary necklaces of length 12 (352) without all-zero and all-one
}
