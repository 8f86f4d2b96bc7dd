// lcmtypes/harden_decode.cmake: the generated decode() refuses impossible length fields (-1) instead of
// throwing (len <= 0: std::length_error, [R1] defect 1), reading past the buffer (len = INT_MIN: SIGSEGV in
// a Release build, found by fuzz/fuzz_lcm_messages) or allocating what the count field says (77 GB).
#include <bot_core/images_t.hpp>
#include <stewart/command_t.hpp>
#include <stewart/leg_readings_t.hpp>

#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

namespace {

template <class M>
std::vector<std::uint8_t> encode(const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

void putBe32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

}  // namespace

TEST_CASE("string length fields <= 0 are refused, not thrown or read past the buffer", "[lcmtypes][bad-input]") {
  stewart::leg_readings_t legs{};
  legs.seq = 3;
  legs.controller_message = "moving";
  const auto good = encode(legs);
  stewart::leg_readings_t out;
  REQUIRE(out.decode(good.data(), 0, static_cast<int>(good.size())) == static_cast<int>(good.size()));
  CHECK(out.controller_message == "moving");
  // The string's length field follows fingerprint 8, utime 8, seq 8, q_mm 48, controller_state 1.
  for (const std::uint32_t len : {0u, 0xFFFFFFFFu, 0xFFFFFFFBu, 0x80000000u}) {
    auto bad = good;
    putBe32(bad, 73, len);
    INFO("length field " << static_cast<std::int32_t>(len));
    int r = 0;
    CHECK_NOTHROW(r = out.decode(bad.data(), 0, static_cast<int>(bad.size())));  // before: throw or SIGSEGV
    CHECK(r == -1);
  }
  stewart::command_t cmd{};
  cmd.argument = "a";
  cmd.sender = "b";
  auto bad = encode(cmd);
  putBe32(bad, 8 + 8 + 1, 0x80000000u);  // argument's length field
  stewart::command_t c;
  int r = 0;
  CHECK_NOTHROW(r = c.decode(bad.data(), 0, static_cast<int>(bad.size())));
  CHECK(r == -1);
}

TEST_CASE("array count fields beyond the bytes left are refused before allocating", "[lcmtypes][bad-input]") {
  bot_core::images_t pair{};
  pair.n_images = 1;
  pair.image_types = {bot_core::images_t::LEFT};
  bot_core::image_t im{};
  im.width = 2;
  im.height = 1;
  im.row_stride = 2;
  im.size = 2;
  im.data = {7, 9};
  pair.images = {im};
  const auto good = encode(pair);
  bot_core::images_t out;
  REQUIRE(out.decode(good.data(), 0, static_cast<int>(good.size())) == static_cast<int>(good.size()));
  // nmetadata is the last int32 (no metadata follows); 2^31 - 1 asked lcm-gen for 2^31 × sizeof(image_metadata_t).
  auto bad = good;
  putBe32(bad, bad.size() - 4, 0x7FFFFFFFu);
  CHECK(out.decode(bad.data(), 0, static_cast<int>(bad.size())) == -1);
  bad = good;
  putBe32(bad, 8 + 8, 0x7FFFFFFFu);  // n_images
  CHECK(out.decode(bad.data(), 0, static_cast<int>(bad.size())) == -1);
}
