// bot_core image decoding (daemon/image_view.* + daemon/image_decode.*): the bytes are a whole
// bot_core.image_t or images_t message (the seed corpus holds real ones of every pixel format and
// PNG / JPEG payloads); whatever parses is decoded at the calibrated size the message claims.
// Property: no crash, no sanitizer finding, and a refusal always carries a reason.
#include "daemon/image_decode.hpp"
#include "daemon/image_view.hpp"

#include <opencv2/core.hpp>

#include <cstdlib>

using namespace stewart::daemon;

namespace {

void decodeView(const ImageView& v) {
  // The calibrated size is the message's own, bounded so that a raw image stays small.
  if (v.width <= 0 || v.height <= 0 || v.width > 4096 || v.height > 4096) return;
  cv::Mat grey(v.height, v.width, CV_8UC1);
  ImageDecodeScratch scratch;
  const ImageDecodeResult r = decodeToGrey(v, v.width, v.height, grey, scratch);
  if (!r.ok() && r.detail.empty()) std::abort();  // every refusal says why
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ImageView one;
  if (parseImageMessage(data, size, one) == Reason::None) decodeView(one);
  ImagesView pair;
  if (parseImagesMessage(data, size, pair) == Reason::None)
    for (int i = 0; i < pair.n_images && i < kMaxImagesPerMessage; ++i) decodeView(pair.images[static_cast<std::size_t>(i)]);
  return 0;
}
