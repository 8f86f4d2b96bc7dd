// The ring-code decoder on image patches (vision/targets/detector): the input is a grey patch
// (first byte: side 16…79 px; a seed corpus of rendered targets), detected in full and refined
// from a guess ellipse taken from the next bytes.
// Property: no crash, no sanitizer finding, every detection inside the patch.
#include "fuzz_input.hpp"

#include "vision/targets/detector.hpp"

#include <opencv2/core.hpp>

#include <cstring>

using namespace stewart::vision::targets;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stewart::fuzz::Bytes in(data, size);
  const int side = 16 + in.u8() % 64;
  const int bits = (in.u8() % 2) ? 12 : 14;
  Ellipse guess;
  guess.centre = {in.u8() % side, in.u8() % side};
  guess.a = 2 + in.u8() % 40;
  guess.b = 2 + in.u8() % 40;
  guess.theta = in.u8() / 40.0;
  cv::Mat patch(side, side, CV_8UC1, cv::Scalar(0));
  const std::size_t n = std::min(in.left(), patch.total());
  std::memcpy(patch.data, in.rest(), n);
  DetectorOptions o;
  o.bits = bits;
  o.min_dot_diameter_px = 4;
  RingTargetDetector detector(o);
  for (const auto& d : detector.detect(patch))
    if (!(d.centre.x() >= -1 && d.centre.y() >= -1 && d.centre.x() <= side + 1 && d.centre.y() <= side + 1))
      std::abort();
  detector.refine(patch, guess, Polarity::Light);
  detector.refine(patch, guess, Polarity::Dark, true);
  return 0;
}
