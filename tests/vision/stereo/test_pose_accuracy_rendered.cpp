// Acceptance item 2 of [V2] on rendered images: the reference rig's two
// 2048×1536 images rendered with the coded targets of the layout (blur σ 0.8 px
// before pixel integration, noise σ 2 grey levels, distortion), the [V1]
// detector (dot ellipse fitted on the grey levels), then triangulation with the
// eccentricity corrected from the cluster planes → clusters → frames → pose.
// Two camera placements: the reference rig (35° elevation) and the
// simulated rig's (config/rig.yaml `sim:`, 57.5°), which the demo measures with.
#include "accuracy_procedure.hpp"
#include "rendered_source.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>

using namespace stewart;
using namespace stewart::vision;
using namespace stewart::vision::test;

namespace {
int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

void checkAcceptance(const char* what, const ReferenceScene& s) {
  const int poses = envInt("STEWART_RENDERED_POSES", 30), procedures = envInt("STEWART_RENDERED_PROCEDURES", 2);
  const AccuracyFigures f = runAccuracy(s, renderedDetections(), 5, poses, 1, procedures);
  std::printf("rendered, %s (%d poses, %d ASME procedures): ASME %.2f um (max %.2f), pose %.2f um / %.5f deg, "
              "one {aa} hidden %.2f um / %.5f deg, predicted %.2f um / %.5f deg, failures %d\n",
              what, f.poses, procedures, f.single_point_um, f.single_point_max_um, f.pos_rms_um, f.ori_rms_deg,
              f.pos_rms_hidden_um, f.ori_rms_hidden_deg, f.pos_pred_um, f.ori_pred_deg, f.failures);
  // [V2] acceptance 2. Failures: a target seen at a grazing angle by one camera together with the
  // hidden one leaves {aa} with 2 (1 of 60 measurements in the reference scene).
  CHECK(f.failures <= f.poses / 10);
  CHECK(f.single_point_um <= 30.0);  // the ASME figure (mean of the procedures; the largest is printed)
  CHECK(f.pos_rms_um <= 15.0);
  CHECK(f.ori_rms_deg <= 0.004);
  CHECK(f.pos_rms_hidden_um <= 30.0);
  CHECK(f.ori_rms_hidden_deg <= 0.01);
  // The measurement is as good as its covariance says (no systematic error left above the noise).
  CHECK(f.pos_rms_um <= 1.5 * f.pos_pred_um);
  CHECK(f.ori_rms_deg <= 1.5 * f.ori_pred_deg);
}
}  // namespace

TEST_CASE("rendered reference rig: ASME single point and pose accuracy against ground truth", "[stereo][rendered]") {
  // The paper's layout (5 mm dots, 25 mm radius) images its dots at ≈ 9 px on this rig, below what
  // the detector decodes reliably when tilted; its figures stand on projected centres (test_pose_accuracy).
  checkAcceptance("reference rig, reference_layout.yaml", makeReferenceScene("reference_layout.yaml"));
}

TEST_CASE("rendered with the simulated rig's camera placement: ASME single point and pose accuracy", "[stereo][rendered]") {
  checkAcceptance("simulated rig's placement, reference_layout.yaml", simPlacementScene());
}
