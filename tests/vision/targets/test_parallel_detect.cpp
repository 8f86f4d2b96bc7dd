// [V3] ParallelRingDetector gives the same detections as one RingTargetDetector
// on the whole frame, also for targets across the strips' boundaries.
#include "vision/targets/detector.hpp"
#include "vision/targets/parallel_detect.hpp"
#include "vision/targets/renderer.hpp"

#include <catch2/catch.hpp>

using namespace stewart::vision::targets;
using stewart::vision::Detections;

TEST_CASE("parallel detection on strips equals detection on the whole frame") {
  const RingCodebook book(14, RingScheme::Schneider);
  cv::Mat canvas = makeCanvas({900, 1800}, 35.0);
  int n = 0;
  for (int row = 0; row < 12; ++row)  // rows every 150 px: some across every strip boundary for 2, 3, 4 threads
    for (int col = 0; col < 5; ++col) {
      Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
      H(0, 0) = 9.0 + col;
      H(1, 1) = 8.0 + col;
      H(0, 1) = 1.5;
      H(0, 2) = 90.0 + 175 * col;
      H(1, 2) = 75.0 + 150 * row;
      paintRingTarget(canvas, ringTarget(book, 15 + 7 * n++, 1.0), H, 215.0, 4);
    }
  const cv::Mat img = finishImage(canvas, {0.8, 2.0, 5});
  DetectorOptions o;
  o.max_dot_diameter_px = 40;
  RingTargetDetector whole(o);
  const Detections ref = whole.detect(img);
  CHECK(ref.size() == 60);
  for (const int threads : {1, 2, 3, 4}) {
    ParallelRingDetector par(o, threads);
    const Detections& got = par.detect(img);
    REQUIRE(got.size() == ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) {
      CHECK(got[i].id == ref[i].id);
      CHECK((got[i].centre - ref[i].centre).norm() < 1e-9);
    }
  }
}
