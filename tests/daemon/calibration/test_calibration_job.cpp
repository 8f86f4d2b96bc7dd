#include "daemon/calibration/calibration_job.hpp"
#include "daemon/calibration/session_files.hpp"
#include "common/yaml_util.hpp"

#include "kinematics/dataset.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/pose_set.hpp"
#include "sim/truth.hpp"

#include <catch2/catch.hpp>
#include <unistd.h>
#include <nlohmann/json.hpp>

using namespace stewart;
using namespace stewart::daemon;
using stewart::yaml::readTextFile;

namespace {

Geometry reference() { return loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml"); }

std::vector<CapturedSample> capture(const Geometry& g, const Geometry& truth, const std::vector<Pose>& poses,
                                    bool validation, std::mt19937_64& rng, double sp = 0.01, double so = 5e-5) {
  std::normal_distribution<double> n(0, 1);
  std::vector<CapturedSample> out;
  for (const Pose& X : poses) {
    CapturedSample c;
    c.index = static_cast<int>(out.size());
    c.validation = validation;
    c.q = inverseKinematics(g, X).q;
    c.pose.mean = forwardKinematics(truth, c.q, X).pose;
    for (int k = 0; k < 3; ++k) c.pose.mean.t[k] += sp * n(rng);
    for (int k = 0; k < 3; ++k) c.pose.mean.angles[k] += so * n(rng);
    Vec6 v;
    v << Vec3::Constant(sp * sp), Vec3::Constant(so * so);
    c.pose.covariance = v.asDiagonal();
    c.pose.ok = true;
    out.push_back(c);
  }
  return out;
}

}  // namespace

TEST_CASE("calibration job: identifies, validates on held-out poses, accepts, reports") {
  const Geometry g = reference();
  const sim::Truth truth = sim::drawTruth(g, sim::TruthOptions{});
  std::mt19937_64 rng(4);
  auto samples = capture(g, truth.geometry, gridPoseSet(g, PoseSetSpec{}).poses, false, rng);
  const auto val = capture(g, truth.geometry, randomWorkspacePoses(g, PoseSetSpec{}, 30, rng), true, rng);
  samples.insert(samples.end(), val.begin(), val.end());
  const CalibrationResult r = runCalibration(g, samples);
  INFO(r.reason);
  REQUIRE(r.accepted);
  CHECK(r.n_calibration == 72);
  CHECK(r.n_validation == 30);
  CHECK(r.validation.before.mean_mm > 2.0);
  CHECK(r.validation.after.mean_mm < 0.05);
  const auto j = nlohmann::json::parse(r.reportJson("cal-1"));
  for (const char* k : {"before_mean_mm", "before_max_mm", "after_mean_mm", "after_max_mm", "before_mean_deg",
                        "before_max_deg", "after_mean_deg", "after_max_deg", "improvement_position_pct",
                        "improvement_orientation_pct", "identified_params", "iterations", "condition_number",
                        "n_poses"})
    CHECK(j.contains(k));
  CHECK(j["improvement_position_pct"].get<double>() > 90);
  // samples.csv is a dataset `stewart identify` reads.
  const Dataset d = parseDataset(samplesCsv(samples), "samples.csv");
  CHECK(d.calibration.size() == 72);
  CHECK(d.validation.size() == 30);
  CHECK((d.validation[3].measured.t - samples[75].pose.mean.t).norm() < 1e-8);
}

TEST_CASE("calibration job gate: nothing accepted when the held-out error does not improve") {
  const Geometry g = reference();
  const sim::Truth truth = sim::drawTruth(g, sim::TruthOptions{});
  std::mt19937_64 rng(5);
  auto samples = capture(g, truth.geometry, gridPoseSet(g, PoseSetSpec{}).poses, false, rng);
  // Held-out poses from a *different* platform state (e.g. the rig was bumped): the
  // identified model predicts them worse than the nominal one.
  const Geometry other = g.perturbed(-truth.delta_zeta);
  const auto val = capture(g, other, randomWorkspacePoses(g, PoseSetSpec{}, 20, rng), true, rng);
  samples.insert(samples.end(), val.begin(), val.end());
  const CalibrationResult r = runCalibration(g, samples);
  CHECK_FALSE(r.accepted);
  CHECK(r.reason.find("did not improve") != std::string::npos);
}

TEST_CASE("calibration job: too few poses is refused with the reason, and a hold-out share without validation poses") {
  const Geometry g = reference();
  const sim::Truth truth = sim::drawTruth(g, sim::TruthOptions{});
  std::mt19937_64 rng(6);
  auto few = capture(g, truth.geometry, gridPoseSet(g, PoseSetSpec{}).poses, false, rng);
  few.resize(5);
  CalibrationResult r = runCalibration(g, few);
  CHECK_FALSE(r.accepted);
  CHECK(r.reason.find("at least 7") != std::string::npos);

  auto all = capture(g, truth.geometry, gridPoseSet(g, PoseSetSpec{}).poses, false, rng);
  CalibrationOptions o;
  o.holdout_every = 6;
  r = runCalibration(g, all, o);
  CHECK(r.accepted);
  CHECK(r.n_validation == 12);
  CHECK(r.n_calibration == 60);
}

TEST_CASE("session files: written atomically, geometry only when accepted") {
  const Geometry g = reference();
  const sim::Truth truth = sim::drawTruth(g, sim::TruthOptions{});
  std::mt19937_64 rng(7);
  auto samples = capture(g, truth.geometry, gridPoseSet(g, PoseSetSpec{}).poses, false, rng);
  const auto val = capture(g, truth.geometry, randomWorkspacePoses(g, PoseSetSpec{}, 10, rng), true, rng);
  samples.insert(samples.end(), val.begin(), val.end());
  char d[] = "/tmp/stewart-session-XXXXXX";
  REQUIRE(::mkdtemp(d));
  const std::string dir = std::string(d) + "/nested/session";
  SessionFiles w;
  const CalibrationResult ok = runCalibration(g, samples);
  REQUIRE(ok.accepted);
  REQUIRE(writeSessionFiles(dir, "cal-7", g, ok, samples, &w).empty());
  const Geometry id = loadGeometry(w.geometry);
  CHECK((id.parameters() - truth.geometry.parameters()).cwiseAbs().maxCoeff() < 1.0);
  CHECK(parseDataset(readTextFile(w.samples_csv), "samples.csv").calibration.size() == 72);
  CHECK(readTextFile(w.report_txt).find("ACCEPTED") != std::string::npos);

  // A rejected result leaves the accepted geometry of an earlier run in place.
  CalibrationResult bad = ok;
  bad.accepted = false;
  bad.reason = "held-out error did not improve";
  bad.summary.identified = g.perturbed(Vec42::Constant(5.0));
  SessionFiles w2;
  REQUIRE(writeSessionFiles(dir, "cal-8", g, bad, samples, &w2).empty());
  CHECK(w2.geometry.empty());
  CHECK((loadGeometry(dir + "/geometry.yaml").parameters() - id.parameters()).norm() == 0.0);
  CHECK(readTextFile(dir + "/report.txt").find("NOT ACCEPTED") != std::string::npos);
}

// [R1] defect 2: a resumed session whose remaining poses were all skipped ran the identification on
// 11 calibration and 0 held-out poses and accepted it (`accepted: true, n_validation: 0`).
TEST_CASE("calibration job gate: never accepted without the held-out poses the schedule asks for", "[R1]") {
  const Geometry g = reference();
  const sim::Truth truth = sim::drawTruth(g, sim::TruthOptions{});
  std::mt19937_64 rng(7);
  auto cal = capture(g, truth.geometry, gridPoseSet(g, PoseSetSpec{}).poses, false, rng);
  cal.resize(11);
  CalibrationOptions o;
  o.expected_validation = 30;
  CHECK(o.requiredValidation() == 24);  // 80 % of 30
  CalibrationResult r = runCalibration(g, cal, o);
  INFO(r.reason);
  CHECK_FALSE(r.accepted);
  CHECK(r.n_validation == 0);
  CHECK(r.reason.find("0 of the schedule's 30 held-out poses were measured, 24 are required") != std::string::npos);
  // 23 of 30 held out: still too few; 24: judged (and accepted, the data are good).
  auto all = capture(g, truth.geometry, gridPoseSet(g, PoseSetSpec{}).poses, false, rng);
  const auto val = capture(g, truth.geometry, randomWorkspacePoses(g, PoseSetSpec{}, 24, rng), true, rng);
  auto some = all;
  some.insert(some.end(), val.begin(), val.end() - 1);
  CHECK_FALSE(runCalibration(g, some, o).accepted);
  some.push_back(val.back());
  r = runCalibration(g, some, o);
  INFO(r.reason);
  CHECK(r.accepted);
  // An explicit minimum overrides the fraction; 0 turns the minimum off.
  o.min_validation = 30;
  CHECK(o.requiredValidation() == 30);
  CHECK_FALSE(runCalibration(g, some, o).accepted);
  o.min_validation = 0;
  CHECK(runCalibration(g, some, o).accepted);
  // A schedule without validation poses asks for none (the hold-out share or the residuals judge).
  CalibrationOptions none;
  CHECK(none.requiredValidation() == 0);
}
