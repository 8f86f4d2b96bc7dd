// stewart survey: clusters' geometry and bb_T_ee from many stereo pairs;
// stewart measure: targets, frames and the platform pose of one pair (§4, Eq. 15-19).
#include "stereo_common.hpp"

#include "common/config_error.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace stewart::cli {

using namespace stewart::vision;

namespace {

std::string transformYaml(const Eigen::Isometry3d& T) {
  Pose p;
  poseFromIsometry(T, p);
  char buf[256];
  std::snprintf(buf, sizeof buf, "{t_mm: [%.6f, %.6f, %.6f], angles_deg: [%.9f, %.9f, %.9f]}", p.t[0], p.t[1], p.t[2],
                rad2deg(p.angles[0]), rad2deg(p.angles[1]), rad2deg(p.angles[2]));
  return buf;
}

std::string indent(const std::string& s, const std::string& pad) {
  std::string out;
  std::size_t a = 0;
  while (a < s.size()) {
    const std::size_t b = s.find('\n', a);
    out += pad + s.substr(a, b == std::string::npos ? std::string::npos : b - a + 1);
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

const char* schemeName(TargetFamily f) {
  switch (f) {
    case TargetFamily::RingCodeSchneider: return "schneider";
    case TargetFamily::RingCodeCctDecode: return "cctdecode";
    case TargetFamily::AprilTag36h11: return "apriltag36h11";
    case TargetFamily::PlainDot: return "dot";
  }
  return "schneider";
}

nlohmann::json clusterJson(const ClusterPose& c) {
  nlohmann::json j{{"ok", c.ok()}, {"status", toString(c.status)}, {"visible", c.visible}, {"used", c.used}};
  if (c.ok()) {
    j["cam_T"] = toJson(c.T);
    j["rms_mm"] = c.rms_mm;
    std::vector<int> rej(c.rejected_ids.begin(), c.rejected_ids.begin() + (c.visible - c.used));
    j["rejected_ids"] = rej;
  }
  return j;
}

}  // namespace

void registerStereoMeasure(CLI::App& app) {
  // ---- survey ------------------------------------------------------------------
  {
    struct Opts {
      std::string stereo, layout, out_layout, out_bb_t_ee;
      std::vector<std::string> files;
      double sigma_px = 0.02;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    CLI::App* c = app.add_subcommand(
        "survey", "Survey the clusters {bb}, {aa}, {ee} (their targets in their own frames) and measure bb_T_ee "
                  "(Eq. 15), averaged over many stereo pairs");
    addStereoOptions(*c, o->stereo, o->sigma_px);
    c->add_option("--layout", o->layout, "Target layout YAML (nominal)")->required();
    c->add_option("--out-layout", o->out_layout, "Surveyed layout YAML to write (same format, measured coordinates)")
        ->required();
    c->add_option("--out-bb-t-ee", o->out_bb_t_ee, "bb_T_ee YAML to write (with its covariance)")->required();
    c->add_option("pairs", o->files, "LEFT RIGHT … (detections JSON or images, per pair)")->required();
    c->add_flag("--json", o->json, "Print JSON");
    c->callback([o] {
      const StereoRig rig = loadStereo(o->stereo);
      const TargetLayout layout = loadLayout(o->layout);
      const auto frames = triangulatePairs(rig, readPairs(o->files, o->sigma_px, &rig, &layout), {}, &layout);
      const SurveyResult bb = surveyCluster(layout.bb, frames), aa = surveyCluster(layout.aa, frames),
                         ee = surveyCluster(layout.ee, frames);
      for (const SurveyResult* s : {&bb, &aa, &ee})
        if (!s->ok) throw Exit{exit_code::kFailed, "survey: " + s->reason + " — every target of the cluster must be seen by both cameras"};
      const BbTee b = measureBbTee(bb.survey, ee.survey, frames);
      if (!b.ok) throw Exit{exit_code::kFailed, "bb_T_ee: " + b.reason};
      std::string text = "# Surveyed from " + o->layout + " over " + std::to_string(frames.size()) +
                         " stereo pairs by `stewart survey`.\nname: " + (layout.name.empty() ? "surveyed" : layout.name) +
                         "\nscheme: " + schemeName(layout.family) + "\nbits: " + std::to_string(layout.bits) +
                         "\ndot_diameter_mm: " + std::to_string(layout.dot_diameter_mm) + "\nclusters:\n";
      for (const SurveyResult* s : {&bb, &aa, &ee}) text += indent(surveyToYaml(s->survey), "  ");
      text += "transforms:\n  B_T_bb: " + transformYaml(layout.B_T_bb) + "\n  A_T_aa: " + transformYaml(layout.A_T_aa) + "\n";
      try {  // the surveyed layout must load like any layout
        loadTargetLayoutString(text, o->out_layout);
      } catch (const ConfigError& e) {
        throw Exit{exit_code::kFailed, std::string("surveyed layout is inconsistent: ") + e.what()};
      }
      writeOutput(o->out_layout, text);
      writeOutput(o->out_bb_t_ee, bbTeeToYaml(b));
      if (o->json) {
        nlohmann::json j{{"pairs", frames.size()}, {"bb_T_ee", toJson(b.T)}, {"bb_T_ee_frames", b.frames}};
        for (const SurveyResult* s : {&bb, &aa, &ee}) {
          nlohmann::json t = nlohmann::json::array();
          for (std::size_t k = 0; k < s->survey.def.ids.size(); ++k)
            t.push_back({{"id", s->survey.def.ids[k]},
                         {"mm", {s->survey.local[k].x(), s->survey.local[k].y(), s->survey.local[k].z()}},
                         {"scatter_mm", s->survey.std_mm[k]}});
          j[s->survey.def.name] = {{"frames", s->survey.frames}, {"skipped", s->frames_skipped}, {"targets", t}};
        }
        std::cout << j.dump(2) << "\n";
      } else {
        std::cout << text << bbTeeToYaml(b);
      }
    });
  }
  // ---- measure -----------------------------------------------------------------
  {
    struct Opts {
      std::string stereo, layout, bb_t_ee, chain, left, right;
      double sigma_px = 0.02;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    CLI::App* c = app.add_subcommand(
        "measure", "Targets (2D, 3D), frames {bb}/{ee}/{aa} and the platform pose B_T_A of one stereo pair (Eq. 15-19)");
    addStereoOptions(*c, o->stereo, o->sigma_px);
    c->add_option("--layout", o->layout, "Target layout YAML (surveyed, or nominal)")->required();
    addChainOptions(*c, o->bb_t_ee, o->chain);
    c->add_option("LEFT", o->left, "Left image or its detections (JSON of `stewart targets detect --json`)")->required();
    c->add_option("RIGHT", o->right, "Right image or its detections (JSON)")->required();
    c->add_flag("--json", o->json, "Print JSON");
    c->callback([o] {
      const StereoPoseModel m = loadPoseModel(o->stereo, o->layout, o->chain, o->bb_t_ee);
      const auto pairs = readPairs({o->left, o->right}, o->sigma_px, &m.pose.rig, &m.pose.layout);
      StereoPoseData d(m);
      const PoseMeasurement& pm = measureStereoPose(m, d, pairs[0].first, pairs[0].second).measurement;
      const std::vector<TriangulatedPoint>& points = d.pose.points;
      if (o->json) {
        nlohmann::json t = nlohmann::json::array();
        for (const auto& p : points) t.push_back(toJson(p));
        nlohmann::json j{{"targets", t},
                         {"aa", clusterJson(pm.aa)},
                         {"ee", clusterJson(pm.ee)},
                         {"bb", clusterJson(pm.bb)},
                         {"ok", pm.ok()},
                         {"status", toString(pm.status)}};
        if (pm.ok()) {
          j["bb_T_aa"] = toJson(pm.bb_T_aa);
          j["pose"] = cli::toJson(pm.pose);
          std::vector<double> sd;
          for (int k = 0; k < 6; ++k) sd.push_back(std::sqrt(pm.covariance(k, k)) * (k < 3 ? 1.0 : 180.0 / M_PI));
          j["pose_std"] = sd;  // mm, mm, mm, deg, deg, deg
          std::vector<double> cov(pm.covariance.data(), pm.covariance.data() + 36);
          j["pose_covariance"] = cov;  // (x, y, z, α, β, γ) in mm and rad, column-major
        }
        std::cout << j.dump(2) << "\n";
      } else {
        std::printf("%5s %-40s %12s %12s %12s %9s\n", "id", "status", "x (mm)", "y (mm)", "z (mm)", "res (px)");
        for (const auto& p : points)
          std::printf("%5d %-40.40s %12.4f %12.4f %12.4f %9.3f\n", p.id, toString(p.status), p.X.x(), p.X.y(), p.X.z(),
                      std::max(p.residual_left.norm(), p.residual_right.norm()));
        for (const auto& [name, cp] : {std::pair<const char*, const ClusterPose*>{"aa", &pm.aa}, {"ee", &pm.ee}, {"bb", &pm.bb}})
          std::printf("{%s}: %s, %d of %d targets, rms %.4f mm\n", name, toString(cp->status), cp->used, cp->visible,
                      cp->rms_mm);
        if (pm.ok())
          std::printf("pose B_T_A: t = [%.4f, %.4f, %.4f] mm (std %.4f, %.4f, %.4f)\n"
                      "(alpha, beta, gamma) = (%.5f, %.5f, %.5f) deg (std %.5f, %.5f, %.5f)\n",
                      pm.pose.t[0], pm.pose.t[1], pm.pose.t[2], std::sqrt(pm.covariance(0, 0)),
                      std::sqrt(pm.covariance(1, 1)), std::sqrt(pm.covariance(2, 2)), rad2deg(pm.pose.angles[0]),
                      rad2deg(pm.pose.angles[1]), rad2deg(pm.pose.angles[2]), rad2deg(std::sqrt(pm.covariance(3, 3))),
                      rad2deg(std::sqrt(pm.covariance(4, 4))), rad2deg(std::sqrt(pm.covariance(5, 5))));
      }
      if (!pm.ok()) throw Exit{exit_code::kFailed, std::string("no pose: ") + toString(pm.status)};
    });
  }
}

}  // namespace stewart::cli
