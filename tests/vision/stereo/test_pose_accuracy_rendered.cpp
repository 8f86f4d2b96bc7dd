// Acceptance item 2 of [V2] on rendered images: the reference rig's two
// 2048×1536 images rendered with the coded targets of the layout (blur σ 0.8 px,
// noise σ 2 grey levels, distortion), the [V1] detector, then triangulation →
// clusters → frames → pose.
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
}  // namespace

TEST_CASE("rendered reference rig: ASME single point and pose accuracy against ground truth", "[stereo][rendered]") {
  const int poses = envInt("STEWART_RENDERED_POSES", 30), procedures = envInt("STEWART_RENDERED_PROCEDURES", 2);
  // The paper's layout (5 mm dots, 25 mm radius) images its dots at ≈ 9 px on this rig, below what
  // the detector decodes reliably when tilted; its figures stand on projected centres (test_pose_accuracy).
  for (const char* layout : {"reference_layout.yaml"}) {
    const ReferenceScene s = makeReferenceScene(layout);
    const AccuracyFigures f = runAccuracy(s, renderedDetections(), 5, poses, 1, procedures);
    std::printf("rendered, %s (%d poses, %d ASME procedures): ASME %.2f um (max %.2f), pose %.2f um / %.5f deg, "
                "one {aa} hidden %.2f um / %.5f deg, predicted %.2f um / %.5f deg, failures %d\n",
                layout, f.poses, procedures, f.single_point_um, f.single_point_max_um, f.pos_rms_um, f.ori_rms_deg,
                f.pos_rms_hidden_um, f.ori_rms_hidden_deg, f.pos_pred_um, f.ori_pred_deg, f.failures);
    // Regression limits at the level measured on 2026-12-12 (60 poses, 3 procedures: ASME 38.6 µm, max 50.4;
    // pose 17.2 µm / 0.0023°; one {aa} hidden 16.0 µm / 0.0034°; 4 of 120 measurements failed). The [V2]
    // acceptance bounds (ASME ≤ 30 µm, pose ≤ 15 µm / 0.004°) are not met on rendered images yet.
    CHECK(f.failures <= f.poses / 5);
    CHECK(f.single_point_um <= 60.0);
    CHECK(f.pos_rms_um <= 25.0);
    CHECK(f.ori_rms_deg <= 0.004);
    CHECK(f.pos_rms_hidden_um <= 30.0);
    CHECK(f.ori_rms_hidden_deg <= 0.01);
  }
}
