// daemon/image_decode: every accepted format converts to the same grey image;
// every malformed image is refused with its reason.
#include "daemon/image_decode.hpp"

#include "encoded_bomb.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

using namespace stewart::daemon;
using bot_core::image_t;

namespace {
constexpr int W = 64, H = 48;

cv::Mat testGrey() {
  cv::Mat g(H, W, CV_8UC1);
  std::mt19937 rng(7);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) g.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>((r * 5 + c * 3 + rng() % 7) & 0xFF);
  return g;
}

image_t raw(const cv::Mat& m, int format, int stride_pad = 0) {
  image_t img;
  img.utime = 1;
  img.width = m.cols;
  img.height = m.rows;
  img.pixelformat = format;
  const int row = static_cast<int>(m.cols * m.elemSize());
  img.row_stride = row + stride_pad;
  for (int r = 0; r < m.rows; ++r) {
    const auto* p = m.ptr<std::uint8_t>(r);
    img.data.insert(img.data.end(), p, p + row);
    img.data.insert(img.data.end(), static_cast<std::size_t>(stride_pad), 0);
  }
  img.size = static_cast<std::int32_t>(img.data.size());
  img.nmetadata = 0;
  return img;
}

image_t compressed(const cv::Mat& g, const char* ext) {
  image_t img = raw(g, image_t::PIXEL_FORMAT_MJPEG);
  cv::imencode(ext, g, img.data);
  img.row_stride = 0;
  img.size = static_cast<std::int32_t>(img.data.size());
  return img;
}

ImageDecodeResult run(const image_t& img, cv::Mat& out) {
  ImageDecodeScratch s;
  out.create(H, W, CV_8UC1);
  return decodeToGrey(img, W, H, out, s);
}
}  // namespace

TEST_CASE("GRAY and padded GRAY and BGR and RGB and LE_GRAY16 and PNG decode to the same grey image", "[daemon][decode]") {
  const cv::Mat g = testGrey();
  cv::Mat out;
  REQUIRE(run(raw(g, image_t::PIXEL_FORMAT_GRAY), out).ok());
  CHECK(cv::norm(out, g, cv::NORM_INF) == 0);
  REQUIRE(run(raw(g, image_t::PIXEL_FORMAT_GRAY, 16), out).ok());
  CHECK(cv::norm(out, g, cv::NORM_INF) == 0);
  cv::Mat bgr, rgb;
  cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(g, rgb, cv::COLOR_GRAY2RGB);
  REQUIRE(run(raw(bgr, image_t::PIXEL_FORMAT_BGR), out).ok());
  CHECK(cv::norm(out, g, cv::NORM_INF) <= 1);
  REQUIRE(run(raw(rgb, image_t::PIXEL_FORMAT_RGB), out).ok());
  CHECK(cv::norm(out, g, cv::NORM_INF) <= 1);
  cv::Mat g16;
  g.convertTo(g16, CV_16U, 256.0);
  REQUIRE(run(raw(g16, image_t::PIXEL_FORMAT_LE_GRAY16), out).ok());
  CHECK(cv::norm(out, g, cv::NORM_INF) == 0);
  REQUIRE(run(compressed(g, ".png"), out).ok());  // lossless
  CHECK(cv::norm(out, g, cv::NORM_INF) == 0);
}

TEST_CASE("JPEG payloads decode close to the original", "[daemon][decode]") {
  const cv::Mat g = testGrey();
  cv::Mat out;
  REQUIRE(run(compressed(g, ".jpg"), out).ok());
  CHECK(cv::norm(out, g, cv::NORM_L1) / (W * H) < 6.0);
}

TEST_CASE("malformed images are refused with their reason", "[daemon][decode][bad-input]") {
  const cv::Mat g = testGrey();
  cv::Mat out;
  SECTION("size disagrees with row_stride × height") {
    image_t img = raw(g, image_t::PIXEL_FORMAT_GRAY);
    img.data.resize(img.data.size() - 10);
    img.size = static_cast<std::int32_t>(img.data.size());
    CHECK(run(img, out).reason == Reason::ImageSizeMismatch);
  }
  SECTION("size field disagrees with the data") {
    image_t img = raw(g, image_t::PIXEL_FORMAT_GRAY);
    img.size += 1;
    CHECK(run(img, out).reason == Reason::ImageSizeMismatch);
  }
  SECTION("row_stride smaller than a row") {
    image_t img = raw(g, image_t::PIXEL_FORMAT_GRAY);
    img.row_stride = W - 1;
    CHECK(run(img, out).reason == Reason::ImageSizeMismatch);
  }
  SECTION("dimensions disagree with the calibration") {
    cv::Mat small;
    cv::resize(g, small, cv::Size(W / 2, H / 2));
    const ImageDecodeResult r = run(raw(small, image_t::PIXEL_FORMAT_GRAY), out);
    CHECK(r.reason == Reason::ImageCalibrationMismatch);
    CHECK(r.detail.find("32x24") != std::string::npos);
  }
  SECTION("unknown pixel formats") {
    for (int f : {static_cast<int>(image_t::PIXEL_FORMAT_YUYV), static_cast<int>(image_t::PIXEL_FORMAT_INVALID), 42}) {
      CHECK(run(raw(g, f), out).reason == Reason::ImageUnknownPixelFormat);
    }
  }
  SECTION("corrupt JPEG: truncated and overwritten") {
    image_t img = compressed(g, ".jpg");
    img.data.resize(img.data.size() / 4);
    for (std::size_t i = 200; i < img.data.size(); i += 13) img.data[i] ^= 0x5A;
    img.size = static_cast<std::int32_t>(img.data.size());
    CHECK(run(img, out).reason == Reason::ImageCorruptCompressed);
  }
  SECTION("corrupt PNG: signature followed by garbage, also after a good image") {
    ImageDecodeScratch s;
    out.create(H, W, CV_8UC1);
    REQUIRE(decodeToGrey(compressed(g, ".png"), W, H, out, s).ok());  // leaves a decoded image in the scratch
    image_t img = compressed(g, ".png");
    for (std::size_t i = 8; i < img.data.size(); ++i) img.data[i] = static_cast<std::uint8_t>(i * 7);
    CHECK(decodeToGrey(img, W, H, out, s).reason == Reason::ImageCorruptCompressed);
  }
  SECTION("MJPEG label on bytes that are neither JPEG nor PNG") {
    image_t img = raw(g, image_t::PIXEL_FORMAT_MJPEG);
    CHECK(run(img, out).reason == Reason::ImageCorruptCompressed);
  }
  SECTION("compressed payload of another size than the message says") {
    cv::Mat big;
    cv::resize(g, big, cv::Size(W * 2, H * 2));
    image_t img = compressed(big, ".png");
    img.width = W;
    img.height = H;
    CHECK(run(img, out).reason == Reason::ImageSizeMismatch);
  }
  SECTION("decompression bomb: a PNG header claiming 20000 x 20000 is refused before decoding ([R1] defect 8)") {
    image_t img = compressed(g, ".png");
    img.data = stewart::test::pngClaiming(20000, 20000);
    img.size = static_cast<std::int32_t>(img.data.size());
    const ImageDecodeResult r = run(img, out);  // before the fix: decoded (2 × 400 MB), then "does not decode"
    CHECK(r.reason == Reason::ImageSizeMismatch);
    CHECK(r.detail.find("PNG header claims 20000x20000; not decoded") != std::string::npos);
  }
  SECTION("a JPEG whose frame header gives another size is refused before decoding") {
    cv::Mat wide;
    cv::resize(g, wide, cv::Size(W * 3, H));
    image_t img = compressed(wide, ".jpg");
    img.width = W;
    const ImageDecodeResult r = run(img, out);
    CHECK(r.reason == Reason::ImageSizeMismatch);
    CHECK(r.detail.find("JPEG header claims 192x48") != std::string::npos);
  }
}

TEST_CASE("stereo message size of the reference cameras", "[daemon][decode]") {
  // 2 × 2048 × 1536 GRAY: the 6.3 MB pair of issue [D1].
  CHECK(stereoMessageBytes(2048, 1536, 1) > 2u * 2048u * 1536u);
  CHECK(stereoMessageBytes(2048, 1536, 1) < 2u * 2048u * 1536u + 200u);
}
