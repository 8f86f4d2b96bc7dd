#include "daemon/image_view.hpp"

#include <bot_core/image_t.hpp>
#include <bot_core/images_t.hpp>

namespace stewart::daemon {

namespace {

/// Reads big-endian integers from [p, end); any read past the end sets `bad`.
struct Reader {
  const std::uint8_t* p;
  const std::uint8_t* end;
  bool bad = false;
  bool need(std::size_t k) {
    if (bad || static_cast<std::size_t>(end - p) < k) bad = true;
    return !bad;
  }
  std::uint64_t be(int bytes) {
    if (!need(static_cast<std::size_t>(bytes))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
    p += bytes;
    return v;
  }
  std::int64_t i64() { return static_cast<std::int64_t>(be(8)); }
  std::int32_t i32() { return static_cast<std::int32_t>(static_cast<std::uint32_t>(be(4))); }
  std::int16_t i16() { return static_cast<std::int16_t>(static_cast<std::uint16_t>(be(2))); }
  const std::uint8_t* bytes(std::int64_t k) {
    if (k < 0) bad = true;
    if (!need(static_cast<std::size_t>(k))) return nullptr;
    const std::uint8_t* q = p;
    p += k;
    return q;
  }
};

/// image_t without its fingerprint (as nested in images_t).
void readImage(Reader& r, ImageView& v) {
  v.utime = r.i64();
  v.width = r.i32();
  v.height = r.i32();
  v.row_stride = r.i32();
  v.pixelformat = r.i32();
  v.size = r.i32();
  v.data = r.bytes(v.size);
  v.nmetadata = r.i32();
  if (v.nmetadata < 0) r.bad = true;
  for (std::int32_t i = 0; i < v.nmetadata && !r.bad; ++i) {
    const std::int32_t key_len = r.i32();  // LCM strings: length incl. the NUL, then the bytes
    r.bytes(key_len);
    const std::int32_t n = r.i32();
    r.bytes(n);
  }
}

}  // namespace

Reason parseImageMessage(const void* buf, std::size_t n, ImageView& out) {
  Reader r{static_cast<const std::uint8_t*>(buf), static_cast<const std::uint8_t*>(buf) + n};
  if (n < 8) return Reason::ImageTruncated;
  if (r.i64() != bot_core::image_t::getHash()) return Reason::ImageBadFingerprint;
  readImage(r, out);
  return r.bad || r.p != r.end ? Reason::ImageTruncated : Reason::None;
}

Reason parseImagesMessage(const void* buf, std::size_t n, ImagesView& out) {
  Reader r{static_cast<const std::uint8_t*>(buf), static_cast<const std::uint8_t*>(buf) + n};
  if (n < 8) return Reason::ImageTruncated;
  if (r.i64() != bot_core::images_t::getHash()) return Reason::ImageBadFingerprint;
  out.utime = r.i64();
  out.n_images = r.i32();
  if (r.bad || out.n_images < 0) return Reason::ImageTruncated;
  if (out.n_images > kMaxImagesPerMessage) return Reason::ImageMissingLeftRight;
  for (std::int32_t i = 0; i < out.n_images; ++i) out.image_types[static_cast<std::size_t>(i)] = r.i16();
  for (std::int32_t i = 0; i < out.n_images && !r.bad; ++i) readImage(r, out.images[static_cast<std::size_t>(i)]);
  return r.bad || r.p != r.end ? Reason::ImageTruncated : Reason::None;
}

}  // namespace stewart::daemon
