#include "rendered_source.hpp"

#include "vision/stereo/render_view.hpp"
#include "vision/targets/detector.hpp"

#include <memory>

namespace stewart::vision::test {

namespace {

void placeCluster(const ClusterDef& c, const Eigen::Isometry3d& cam_T_cluster, const std::set<int>& hidden,
                  std::vector<PlacedTarget>& out) {
  for (std::size_t k = 0; k < c.ids.size(); ++k) {
    if (hidden.count(c.ids[k])) continue;
    Eigen::Isometry3d T = cam_T_cluster;
    T.translate(c.nominal[k]);
    out.push_back({c.ids[k], T});
  }
}

}  // namespace

void renderPair(const ReferenceScene& s, const Pose& platform, const std::set<int>& hidden, std::uint64_t seed,
                cv::Mat& left, cv::Mat& right, const RenderSettings& settings) {
  static thread_local std::unique_ptr<targets::RingCodebook> book;
  if (!book || book->bits() != s.layout.bits)
    book = std::make_unique<targets::RingCodebook>(s.layout.bits, targets::RingScheme::Schneider);
  std::vector<PlacedTarget> in_left;
  placeCluster(s.layout.bb, s.cam_T_bb(), hidden, in_left);
  placeCluster(s.layout.ee, s.cam_T_ee(), hidden, in_left);
  placeCluster(s.layout.aa, s.cam_T_aa(platform), hidden, in_left);
  Eigen::Isometry3d right_T_left = Eigen::Isometry3d::Identity();
  right_T_left.linear() = s.rig.R;
  right_T_left.translation() = s.rig.T;
  std::vector<PlacedTarget> in_right = in_left;
  for (auto& t : in_right) t.cam_T_target = right_T_left * t.cam_T_target;
  ViewRenderOptions vo;
  vo.ground = settings.ground;
  vo.ink = settings.ink;
  vo.supersample = settings.supersample;
  vo.blur_sigma_px = settings.optics_first ? settings.blur_sigma_px : 0.0;
  if (settings.dot_supersample > 0) vo.dot_supersample = settings.dot_supersample;
  const double r = 0.5 * s.layout.dot_diameter_mm;
  auto view = [&](const CameraIntrinsics& cam, const std::vector<PlacedTarget>& list, std::uint64_t sd) {
    cv::Mat canvas = targets::makeCanvas(cv::Size(cam.width, cam.height), settings.ground);
    paintView(canvas, cam, *book, r, list, vo);
    return targets::finishImage(canvas, {settings.optics_first ? 0.0 : settings.blur_sigma_px, settings.noise_sigma, sd});
  };
  left = view(s.rig.left, in_left, seed);
  right = view(s.rig.right, in_right, seed + 0x9e3779b97f4a7c15ULL);
}

DetectionSource renderedDetections(const RenderSettings& settings) {
  struct State {
    std::unique_ptr<targets::RingTargetDetector> detector;
  };
  auto state = std::make_shared<State>();
  return [settings, state](const ReferenceScene& s, const Pose& platform, const std::set<int>& hidden,
                           std::mt19937& rng, Detections& left, Detections& right) {
    if (!state->detector) {
      targets::DetectorOptions o;
      o.bits = s.layout.bits;
      o.polarity = targets::Polarity::Light;
      state->detector = std::make_unique<targets::RingTargetDetector>(o);
    }
    cv::Mat l, r;
    renderPair(s, platform, hidden, rng(), l, r, settings);
    left = state->detector->detect(l);
    right = state->detector->detect(r);
  };
}

}  // namespace stewart::vision::test
