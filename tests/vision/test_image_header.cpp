// vision/image_header: the size a PNG / JPEG header claims, read before decoding ([R1] defect 8),
// checked against OpenCV's own encoder and decoder and a real JPEG of opencv-doc.
#include "vision/grey_image.hpp"
#include "vision/image_header.hpp"

#include "encoded_bomb.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

using namespace stewart::vision;

namespace {

std::optional<EncodedImageHeader> header(const std::vector<std::uint8_t>& b, std::string& why) {
  return readEncodedImageHeader(b.data(), b.size(), why);
}

std::vector<std::uint8_t> fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("PNG and JPEG headers give the size OpenCV encodes and decodes", "[vision][image-header]") {
  std::mt19937 rng(3);
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(640, 480), cv::Size(37, 1001), cv::Size(4000, 3)}) {
    cv::Mat m(s, CV_8UC3);
    cv::randu(m, 0, 255);
    for (const char* ext : {".png", ".jpg"}) {
      std::vector<std::uint8_t> buf;
      REQUIRE(cv::imencode(ext, m, buf, {cv::IMWRITE_JPEG_PROGRESSIVE, static_cast<int>(rng() % 2)}));
      std::string why;
      const auto h = header(buf, why);
      INFO(ext << " " << s);
      REQUIRE(h);
      CHECK(h->width == s.width);
      CHECK(h->height == s.height);
      CHECK(checkDecodedSize(*h).empty());
    }
  }
  // A camera JPEG (with its own APPn segments) from opencv-doc, against OpenCV's decoder.
  const std::string left = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";
  if (std::filesystem::exists(left)) {
    const auto bytes = fileBytes(left);
    const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
    std::string why;
    const auto h = header(bytes, why);
    REQUIRE(h);
    CHECK(h->format == EncodedImageHeader::Format::Jpeg);
    CHECK(h->width == decoded.cols);
    CHECK(h->height == decoded.rows);
  }
}

TEST_CASE("broken and truncated headers are refused with a reason", "[vision][image-header][bad-input]") {
  std::vector<std::uint8_t> png, jpg;
  cv::imencode(".png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(9)), png);
  cv::imencode(".jpg", cv::Mat(8, 8, CV_8UC1, cv::Scalar(9)), jpg);
  std::string why;
  for (std::size_t n = 0; n < 24; ++n) CHECK_FALSE(readEncodedImageHeader(png.data(), n, why));
  for (std::size_t n = 0; n < 150 && n < jpg.size(); ++n) {
    const auto h = readEncodedImageHeader(jpg.data(), n, why);
    if (h) CHECK(h->width == 8);  // once the SOFn is in, the size is right
  }
  CHECK_FALSE(header({'G', 'I', 'F', '8', '9', 'a'}, why));
  CHECK(why.find("neither PNG") != std::string::npos);
  auto zero = stewart::test::pngClaiming(0, 16);
  CHECK_FALSE(header(zero, why));
  CHECK(why.find("invalid size") != std::string::npos);
}

TEST_CASE("a PNG claiming 60000 x 60000 is refused before decoding", "[vision][image-header][bad-input]") {
  const auto bomb = stewart::test::pngClaiming(60000, 60000);
  std::string why;
  const auto h = header(bomb, why);
  REQUIRE(h);
  CHECK(h->width == 60000);
  const std::string refusal = checkDecodedSize(*h);
  CHECK(refusal.find("60000x60000") != std::string::npos);

  const auto path = (std::filesystem::temp_directory_path() / "stewart-bomb-60000.png").string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bomb.data()),
                                              static_cast<std::streamsize>(bomb.size()));
  const GreyResult g = readGrey8(path);  // before the fix: OpenCV's CV_IO_MAX_IMAGE_PIXELS assertion was thrown
  CHECK_FALSE(g.ok);
  CHECK(g.reason.find("header claims 60000x60000") != std::string::npos);
  std::filesystem::remove(path);
}
