// The image-based DetectionSource of acceptance item 2: both images of the
// reference scene rendered (coded targets of the layout through the full
// camera model, blur, sensor noise), then the [V1] detector on each.
#pragma once

#include "reference_scene.hpp"

#include <opencv2/core.hpp>

namespace stewart::vision::test {

struct RenderSettings {
  double blur_sigma_px = 0.8;  ///< the issue's rig: blur σ ≈ 0.8 px
  double noise_sigma = 2.0;    ///< noise σ 2 grey levels
  double ground = 30.0, ink = 230.0;
  int supersample = 8;       ///< sub-samples per axis at the code rings' edges
  int dot_supersample = 0;   ///< at the dots' edges; 0: ViewRenderOptions' default
  /// Blur before pixel integration (ViewRenderOptions::blur_sigma_px); false: blur the finished pixels.
  bool optics_first = true;
};

DetectionSource renderedDetections(const RenderSettings& settings = {});

/// Both 8-bit images of the scene for a platform pose (what the cameras would send).
void renderPair(const ReferenceScene& s, const Pose& platform, const std::set<int>& hidden, std::uint64_t seed,
                cv::Mat& left, cv::Mat& right, const RenderSettings& settings = {});

}  // namespace stewart::vision::test
