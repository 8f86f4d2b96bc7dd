// Metrology procedures over sets of stereo pairs: scale bar (§4 Step 1),
// single-point accuracy per ASME B89.4.22 (§4 Step 2), repeatability (§5, Table 2, Eq. 20).
#include "stereo_common.hpp"

#include "vision/stereo/metrology.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

namespace stewart::cli {

using namespace stewart::vision;

void registerMetrology(CLI::App& app) {
  // ---- scale-bar-check ---------------------------------------------------------
  {
    struct Opts {
      std::string stereo;
      std::vector<int> ids;
      double length_mm = 0, sigma_px = 0.02;
      std::vector<std::string> files;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    CLI::App* c = app.add_subcommand(
        "scale-bar-check", "Length of a scale bar (two coded targets) over many stereo pairs: mean, std, max error");
    addStereoOptions(*c, o->stereo, o->sigma_px);
    c->add_option("--ids", o->ids, "A B: the bar's two target IDs")->expected(2)->required();
    c->add_option("--length-mm", o->length_mm, "Certified length of the bar (mm)")->required();
    c->add_option("pairs", o->files, "LEFT RIGHT … (detections JSON or images, per pair)")->required();
    c->add_flag("--json", o->json, "Print JSON");
    c->callback([o] {
      if (!(o->length_mm > 0)) throw Exit{exit_code::kBadInput, "--length-mm must be positive"};
      const StereoRig rig = loadStereo(o->stereo);
      const auto frames = triangulatePairs(rig, readPairs(o->files, o->sigma_px, &rig), {});
      const ScaleBarCheck s = scaleBarCheck(frames, o->ids[0], o->ids[1], o->length_mm);
      if (o->json) {
        std::cout << nlohmann::json{{"n", s.n},           {"missing", s.missing},
                                    {"nominal_mm", s.nominal_mm}, {"mean_mm", s.mean_mm},
                                    {"std_mm", s.std_mm},   {"mean_error_mm", s.mean_error_mm},
                                    {"max_abs_error_mm", s.max_abs_error_mm}}
                         .dump(2)
                  << "\n";
      } else {
        std::printf("scale bar %d-%d, nominal %.4f mm, %d pairs (%d without both targets)\n"
                    "mean %.4f mm (error %+.1f um), std %.1f um, max |error| %.1f um\n",
                    o->ids[0], o->ids[1], s.nominal_mm, s.n, s.missing, s.mean_mm, s.mean_error_mm * 1e3,
                    s.std_mm * 1e3, s.max_abs_error_mm * 1e3);
      }
      if (s.n == 0) throw Exit{exit_code::kFailed, "no pair with both targets triangulated"};
    });
  }
  // ---- single-point ------------------------------------------------------------
  {
    struct Opts {
      std::string stereo, layout;
      int id = 0;
      double sigma_px = 0.02;
      std::vector<std::string> files;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    CLI::App* c = app.add_subcommand(
        "single-point", "Single-point accuracy per ASME B89.4.22: 30 repeated measurements of one target, the "
                        "largest deviation from their mean (§4 Step 2)");
    addStereoOptions(*c, o->stereo, o->sigma_px);
    c->add_option("--id", o->id, "Target ID")->required();
    c->add_option("--layout", o->layout,
                  "Target layout YAML: corrects the eccentricity of the circular targets from their cluster's plane "
                  "(without it the detector's centres are used as they are)");
    c->add_option("pairs", o->files, "LEFT RIGHT … (30 pairs: detections JSON or images)")->required();
    c->add_flag("--json", o->json, "Print JSON");
    c->callback([o] {
      const StereoRig rig = loadStereo(o->stereo);
      const std::optional<TargetLayout> layout =
          o->layout.empty() ? std::nullopt : std::optional<TargetLayout>(loadLayout(o->layout));
      const TargetLayout* lp = layout ? &*layout : nullptr;
      const auto frames = triangulatePairs(rig, readPairs(o->files, o->sigma_px, &rig, lp), {}, lp);
      int missing = 0;
      const auto m = targetSeries(frames, o->id, &missing);
      if (m.empty()) throw Exit{exit_code::kFailed, "target " + std::to_string(o->id) + " was not triangulated in any pair"};
      const SinglePointAccuracy a = singlePointAccuracy(m);
      if (o->json) {
        std::cout << nlohmann::json{{"id", o->id},
                                    {"n", a.n},
                                    {"missing", missing},
                                    {"mean_mm", {a.mean.x(), a.mean.y(), a.mean.z()}},
                                    {"std_mm", {a.std_mm.x(), a.std_mm.y(), a.std_mm.z()}},
                                    {"accuracy_um", a.max_deviation_mm * 1e3},
                                    {"rms_deviation_um", a.rms_deviation_mm * 1e3},
                                    {"warning", a.warning}}
                         .dump(2)
                  << "\n";
      } else {
        std::cout << formatSinglePoint(m, a, o->id);
        if (missing) std::cout << missing << " pair(s) without the target\n";
      }
    });
  }
  // ---- repeatability -----------------------------------------------------------
  {
    struct Opts {
      std::string stereo, layout, bb_t_ee, chain;
      double sigma_px = 0.02;
      std::vector<std::string> files;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    CLI::App* c = app.add_subcommand(
        "repeatability", "Repeatability per §5: repeated measurements of one commanded pose, dP and dPhi (Eq. 20) "
                         "from their mean, as the paper's Table 2");
    addStereoOptions(*c, o->stereo, o->sigma_px);
    c->add_option("--layout", o->layout, "Target layout YAML (surveyed)")->required();
    addChainOptions(*c, o->bb_t_ee, o->chain);
    c->add_option("pairs", o->files, "LEFT RIGHT … (15 pairs: detections JSON or images)")->required();
    c->add_flag("--json", o->json, "Print JSON");
    c->callback([o] {
      const StereoPoseModel m = loadPoseModel(o->stereo, o->layout, o->chain, o->bb_t_ee);
      const auto pairs = readPairs(o->files, o->sigma_px, &m.pose.rig, &m.pose.layout);
      StereoPoseData d(m);
      std::vector<Pose> poses;
      int failed = 0;
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        const PoseMeasurement& pm = measureStereoPose(m, d, pairs[i].first, pairs[i].second).measurement;
        if (pm.ok())
          poses.push_back(pm.pose);
        else {
          ++failed;
          std::cerr << "stewart: warning: pair " << i + 1 << ": no pose (" << toString(pm.status) << ")\n";
        }
      }
      if (poses.empty()) throw Exit{exit_code::kFailed, "no pair gave a pose"};
      const RepeatabilityReport rep = repeatabilityOf(poses);
      if (o->json) {
        nlohmann::json rows = nlohmann::json::array();
        for (std::size_t i = 0; i < poses.size(); ++i)
          rows.push_back({{"pose", cli::toJson(poses[i])}, {"dP_um", rep.deviations[i].dP * 1e3},
                          {"dPhi_arcsec", rad2deg(rep.deviations[i].dPhi) * 3600}});
        std::cout << nlohmann::json{{"n", rep.r.n},
                                    {"failed", failed},
                                    {"mean", cli::toJson(rep.r.mean)},
                                    {"dP_um", rep.r.max_dP_mm * 1e3},
                                    {"dPhi_arcsec", rad2deg(rep.r.max_dPhi_rad) * 3600},
                                    {"rows", rows},
                                    {"warning", rep.warning}}
                         .dump(2)
                  << "\n";
      } else {
        std::cout << formatTable2(poses, rep);
      }
    });
  }
}

}  // namespace stewart::cli
