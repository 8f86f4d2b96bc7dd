// stewart stereo-calibrate: board views of both cameras → stereo file (§4 Step 1).
#include "stereo_common.hpp"

#include "vision/grey_image.hpp"
#include "vision/stereo/stereo_calibration.hpp"

#include <glob.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace stewart::cli {

namespace {

std::vector<std::string> expand(const std::string& pattern) {
  glob_t g{};
  std::vector<std::string> out;
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  ::globfree(&g);
  return out;  // glob sorts
}

}  // namespace

void registerStereoCalibrate(CLI::App& app) {
  struct Opts {
    std::string left, right, board, out;
    bool json = false, rational = false, fix_k3 = false, zero_tangent = false, fix_aspect = false, fix_pp = false,
         fixed_intrinsics = false;
    int window = 7;
    double outlier_factor = 3.0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "stereo-calibrate", "Calibrate the stereo pair from board views: each camera first, then the pair (§4 Step 1)");
  c->add_option("--left", o->left, "Left images (glob, quoted), paired with --right in sorted order")->required();
  c->add_option("--right", o->right, "Right images (glob, quoted)")->required();
  c->add_option("--board", o->board,
                "chessboard:COLSxROWS:SQUARE_MM (inner corners) | charuco:SQUARESXxSQUARESY:SQUARE_MM:MARKER_MM[:DICT] | "
                "circles:COLSxROWS:PITCH_MM | acircles:COLSxROWS:PITCH_MM")
      ->required();
  c->add_option("--out", o->out, "Stereo file to write (OpenCV YAML; atomically)")->required();
  c->add_option("--window", o->window, "cornerSubPix half window (px), limited to 0.45 of the smallest square")
      ->capture_default_str();
  c->add_option("--outlier-factor", o->outlier_factor, "Reject views above this × the median per-view RMS")
      ->capture_default_str();
  c->add_flag("--rational", o->rational, "Rational distortion model (k4-k6)");
  c->add_flag("--fix-k3", o->fix_k3, "k3 = 0");
  c->add_flag("--zero-tangent", o->zero_tangent, "p1 = p2 = 0");
  c->add_flag("--fix-aspect", o->fix_aspect, "fx = fy");
  c->add_flag("--fix-principal-point", o->fix_pp, "Principal point at the image centre");
  c->add_flag("--fixed-intrinsics", o->fixed_intrinsics, "Stereo step with the single-camera intrinsics fixed");
  c->add_flag("--json", o->json, "Print JSON (rms_px, epipolar_px, views_used, views_rejected, views, warnings)");
  c->callback([o] {
    const vision::BoardParse b = vision::parseBoardSpec(o->board);
    if (!b.ok) throw Exit{exit_code::kBadInput, "--board: " + b.reason};
    const auto L = expand(o->left), R = expand(o->right);
    if (L.empty()) throw Exit{exit_code::kBadInput, "--left '" + o->left + "' matches no file"};
    if (R.empty()) throw Exit{exit_code::kBadInput, "--right '" + o->right + "' matches no file"};
    if (L.size() != R.size())
      throw Exit{exit_code::kBadInput, "--left matches " + std::to_string(L.size()) + " files but --right " + std::to_string(R.size()) +
                        "; the two lists are paired in sorted order and must be equally long"};
    std::vector<vision::StereoView> views;
    for (std::size_t i = 0; i < L.size(); ++i) {
      vision::StereoView v{std::filesystem::path(L[i]).filename(), std::filesystem::path(R[i]).filename(), {}, {}};
      const vision::GreyResult gl = vision::readGrey8(L[i]), gr = vision::readGrey8(R[i]);
      if (gl.ok) v.left = gl.grey;
      if (gr.ok) v.right = gr.grey;
      if (!gl.ok) std::cerr << "stewart: warning: " << gl.reason << " (view skipped)\n";
      if (!gr.ok) std::cerr << "stewart: warning: " << gr.reason << " (view skipped)\n";
      views.push_back(v);
    }
    vision::StereoCalibrationOptions so;
    so.corners.refine_half_window = o->window;
    so.rational_model = o->rational;
    so.fix_k3 = o->fix_k3;
    so.zero_tangent = o->zero_tangent;
    so.fix_aspect_ratio = o->fix_aspect;
    so.fix_principal_point = o->fix_pp;
    so.refine_intrinsics_in_stereo = !o->fixed_intrinsics;
    so.outlier_factor = o->outlier_factor;
    so.on_view = [](std::size_t v, std::size_t n, const vision::ViewReport& rep) {  // progress per view, on stderr
      std::cerr << "stewart: view " << v + 1 << "/" << n << " " << rep.left << " " << rep.right << ": "
                << (rep.used ? "board found" : rep.reason) << "\n";
    };
    const vision::StereoCalibrationResult r = vision::calibrateStereo(views, b.board, so);
    if (r.ok) writeOutput(o->out, vision::stereoRigToYaml(r.rig));
    if (o->json) {
      nlohmann::json vj = nlohmann::json::array();
      for (const auto& v : r.views)
        vj.push_back({{"left", v.left}, {"right", v.right}, {"used", v.used}, {"rms_left_px", v.rms_left_px},
                      {"rms_right_px", v.rms_right_px}, {"reason", v.reason}});
      nlohmann::json j{{"ok", r.ok},
                       {"reason", r.reason},
                       {"rms_px", r.rms_px},
                       {"epipolar_px", r.epipolar_px},
                       {"epipolar_sample_px", r.epipolar_sample_px},
                       {"rms_left_px", r.rms_left_px},
                       {"rms_right_px", r.rms_right_px},
                       {"views_used", r.views_used},
                       {"views_rejected", r.views_rejected},
                       {"coverage", {r.coverage_left, r.coverage_right}},
                       {"baseline_mm", r.rig.baseline()},
                       {"views", vj},
                       {"warnings", r.warnings},
                       {"out", r.ok ? o->out : ""}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("%-16s %-16s %5s %9s %9s  %s\n", "left", "right", "used", "rms L px", "rms R px", "reason");
      for (const auto& v : r.views)
        std::printf("%-16s %-16s %5s %9.3f %9.3f  %s\n", v.left.c_str(), v.right.c_str(), v.used ? "yes" : "no",
                    v.rms_left_px, v.rms_right_px, v.reason.c_str());
      if (r.ok)
        std::printf("single cameras: RMS %.3f / %.3f px\nstereo: RMS %.3f px, epipolar %.3f px (mean over both "
                    "directions; OpenCV sample's figure %.3f px), baseline %.3f (board units: mm)\n"
                    "views used %d, rejected %d; written %s\n",
                    r.rms_left_px, r.rms_right_px, r.rms_px, r.epipolar_px, r.epipolar_sample_px, r.rig.baseline(),
                    r.views_used, r.views_rejected, o->out.c_str());
      for (const auto& w : r.warnings) std::cerr << "stewart: warning: " << w << "\n";
    }
    if (!r.ok) throw Exit{exit_code::kFailed, "stereo calibration failed: " + r.reason};
  });
}

}  // namespace stewart::cli
