// Optimal pose sets: the chosen poses are better than uniform ones by the criterion and by the prediction.
#include "kinematics/pose_design.hpp"
#include "kinematics/true_accuracy.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

TEST_CASE("I- and D-optimal 24-pose sets beat 24 uniform poses, predictions are consistent") {
  const Geometry g = test::reference();
  PoseSetSpec spec;
  const std::vector<Pose> grid = accuracyGrid(g, spec);
  const std::vector<Pose> cand = designCandidates(g, spec, 200);
  for (const Pose& p : cand) CHECK(checkWorkspace(g, p).ok());
  const DesignQuality uniform = evaluatePoseSet(g, haltonPoseSet(g, spec, 24).poses, grid);
  REQUIRE(uniform.failure.empty());
  for (DesignCriterion c : {DesignCriterion::DOptimal, DesignCriterion::IOptimal}) {
    PoseDesignOptions o;
    o.criterion = c;
    const PoseDesign d = optimisePoseSet(g, cand, 24, grid, o);
    INFO(toString(c) << ": predicted " << d.quality.predicted_rms_mm << " mm vs uniform " << uniform.predicted_rms_mm);
    REQUIRE(d.quality.failure.empty());
    REQUIRE(d.chosen.size() == 24);
    CHECK(d.quality.log_det > uniform.log_det);
    CHECK(d.quality.predicted_rms_mm < 0.7 * uniform.predicted_rms_mm);
    CHECK(d.quality.condition_number < uniform.condition_number);
  }
  // Fewer than 7 poses cannot determine 42 parameters.
  CHECK_FALSE(evaluatePoseSet(g, haltonPoseSet(g, spec, 6).poses, grid).failure.empty());
}
