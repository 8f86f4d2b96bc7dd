// daemon/image_view: the in-place parser agrees with the generated decode() and
// refuses what decode() refuses (wrong fingerprint, truncation, trailing bytes).
#include "daemon/image_view.hpp"

#include <bot_core/images_t.hpp>
#include <catch2/catch.hpp>

#include <vector>

using namespace stewart::daemon;

namespace {
bot_core::image_t makeImage(std::int64_t utime, int w, int h, std::uint8_t seed) {
  bot_core::image_t im;
  im.utime = utime;
  im.width = w;
  im.height = h;
  im.row_stride = w;
  im.pixelformat = bot_core::image_t::PIXEL_FORMAT_GRAY;
  for (int i = 0; i < w * h; ++i) im.data.push_back(static_cast<std::uint8_t>(seed + i * 13));
  im.size = static_cast<std::int32_t>(im.data.size());
  bot_core::image_metadata_t md;
  md.key = "exposure_us";
  md.value = {1, 2, 3};
  md.n = 3;
  im.metadata = {md, md};
  im.nmetadata = 2;
  return im;
}
template <class M>
std::vector<std::uint8_t> encode(const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
}  // namespace

TEST_CASE("images_t views match the generated decoder", "[daemon][view]") {
  bot_core::images_t m;
  m.utime = 1234567;
  m.n_images = 2;
  m.image_types = {bot_core::images_t::RIGHT, bot_core::images_t::LEFT};
  m.images = {makeImage(11, 8, 4, 1), makeImage(12, 8, 4, 2)};
  const auto b = encode(m);
  ImagesView v;
  REQUIRE(parseImagesMessage(b.data(), b.size(), v) == Reason::None);
  CHECK(v.utime == 1234567);
  CHECK(v.n_images == 2);
  CHECK(v.image_types[0] == bot_core::images_t::RIGHT);
  for (int i = 0; i < 2; ++i) {
    const auto& im = m.images[static_cast<std::size_t>(i)];
    const auto& iv = v.images[static_cast<std::size_t>(i)];
    CHECK(iv.utime == im.utime);
    CHECK(iv.width == 8);
    CHECK(iv.size == 32);
    CHECK(iv.nmetadata == 2);
    CHECK(std::vector<std::uint8_t>(iv.data, iv.data + iv.size) == im.data);
  }
  // Every truncation is refused, and so are trailing bytes and another type's fingerprint.
  for (std::size_t n = 0; n < b.size(); n += 7) CHECK(parseImagesMessage(b.data(), n, v) != Reason::None);
  auto longer = b;
  longer.push_back(0);
  CHECK(parseImagesMessage(longer.data(), longer.size(), v) == Reason::ImageTruncated);
  const auto single = encode(m.images[0]);
  CHECK(parseImagesMessage(single.data(), single.size(), v) == Reason::ImageBadFingerprint);
  ImageView iv;
  REQUIRE(parseImageMessage(single.data(), single.size(), iv) == Reason::None);
  CHECK(iv.utime == 11);
  CHECK(parseImageMessage(b.data(), b.size(), iv) == Reason::ImageBadFingerprint);
  CHECK(parseImageMessage(single.data(), single.size() - 1, iv) == Reason::ImageTruncated);
}

TEST_CASE("a negative size field is refused and not read", "[daemon][view][bad-input]") {
  bot_core::image_t im = makeImage(1, 4, 2, 0);
  auto b = encode(im);
  // size is the int32 after fingerprint (8), utime (8), width, height, row_stride, pixelformat (16).
  b[32] = 0xFF; b[33] = 0xFF; b[34] = 0xFF; b[35] = 0xF0;
  ImageView v;
  CHECK(parseImageMessage(b.data(), b.size(), v) == Reason::ImageTruncated);
}

TEST_CASE("an images_t whose nmetadata claims 2^31 - 1 entries is refused without allocating (scripts/fuzz F1)",
          "[daemon][view][bad-input]") {
  // lcm-gen's image_t decode resizes its metadata vector to nmetadata before checking the buffer: a
  // 200-byte message asked it for 77 GB (fuzz_lcm_messages). The daemon parses received images with
  // the zero-copy view, which checks each length against the bytes left; this pins that it refuses it.
  bot_core::images_t pair;
  pair.utime = 1;
  pair.n_images = 1;
  pair.image_types = {bot_core::images_t::LEFT};
  bot_core::image_t im = makeImage(1, 4, 2, 0);
  im.metadata.clear();
  im.nmetadata = 0;
  pair.images = {im};
  auto b = encode(pair);
  // images_t: fingerprint 8, utime 8, n_images 4, image_types 2; image_t: utime 8, 5 × int32, 8 data bytes.
  const std::size_t at = 8 + 8 + 4 + 2 + 8 + 20 + 8;
  REQUIRE(b.size() == at + 4);
  b[at] = 0x7F; b[at + 1] = 0xFF; b[at + 2] = 0xFF; b[at + 3] = 0xFF;
  ImagesView v;
  CHECK(parseImagesMessage(b.data(), b.size(), v) == Reason::ImageTruncated);
}
