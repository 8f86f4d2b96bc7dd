// stewart targets generate | detect: printable ring-coded target sheets, and
// detection of targets in image files ([V1]; vision/targets/).
#include "common.hpp"

#include "vision/grey_image.hpp"
#include "vision/targets/detector.hpp"
#include "vision/targets/sheet.hpp"
#include "vision/targets/target_config.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <string>
#include <iostream>
#include <memory>

namespace stewart::cli {
namespace {

using namespace stewart::vision::targets;

// "15-18,36,53-56" → {15, 16, 17, 18, 36, 53, 54, 55, 56}
std::vector<int> parseIdList(const std::string& text) {
  std::vector<int> ids;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    try {
      std::size_t used = 0;
      const int a = std::stoi(item, &used);
      int b = a;
      if (used < item.size()) {
        if (item[used] != '-') throw std::invalid_argument("x");
        std::size_t used2 = 0;
        b = std::stoi(item.substr(used + 1), &used2);
        if (used + 1 + used2 != item.size()) throw std::invalid_argument("x");
      }
      if (b < a || b - a > 100000) throw std::invalid_argument("x");
      for (int i = a; i <= b; ++i) ids.push_back(i);
    } catch (const std::exception&) {
      throw Exit{exit_code::kBadInput, "--ids: cannot read '" + item + "'; use a list like 15-18,36,53-56"};
    }
    pos = comma + 1;
  }
  return ids;
}

RingScheme schemeFrom(const std::string& s) {
  const auto v = parseRingScheme(s);
  if (!v) throw Exit{exit_code::kBadInput, "--scheme " + s + ": use schneider or cctdecode"};
  return *v;
}

Polarity polarityFrom(const std::string& s) {
  const auto v = parsePolarity(s);
  if (!v) throw Exit{exit_code::kBadInput, "--polarity " + s + ": use auto, light or dark"};
  return *v;
}

bool endsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

}  // namespace

void registerTargets(CLI::App& app) {
  CLI::App* t = app.add_subcommand("targets", "Ring-coded photogrammetric targets: printable sheets, detection");
  t->require_subcommand(1);

  struct Gen {
    int bits = 14;
    std::string ids, out, scheme = "schneider", polarity = "light";
    double dot_mm = 5, dpi = 300, page_width_mm = 210;
  };
  auto g = std::make_shared<Gen>();
  CLI::App* gen = t->add_subcommand("generate", "Write a 1:1 printable sheet of targets (SVG or PNG)");
  gen->add_option("--bits", g->bits, "N code segments: 8, 10, 12, 14 or 16")->capture_default_str();
  gen->add_option("--ids", g->ids, "target IDs, e.g. 15-18,36-39,53-56")->required();
  gen->add_option("--dot-mm", g->dot_mm, "dot diameter (mm); the code ring reaches 3x the dot radius")->capture_default_str();
  gen->add_option("--out", g->out, "FILE.svg or FILE.png")->required();
  gen->add_option("--dpi", g->dpi, "PNG resolution (dots per inch)")->capture_default_str();
  gen->add_option("--polarity", g->polarity, "light (light targets on dark squares) or dark (dark on white)")
      ->capture_default_str();
  gen->add_option("--scheme", g->scheme, "schneider or cctdecode")->capture_default_str();
  gen->add_option("--page-width-mm", g->page_width_mm, "sheet width; the height grows to fit")->capture_default_str();
  gen->callback([g] {
    SheetOptions o;
    o.bits = g->bits;
    o.scheme = schemeFrom(g->scheme);
    o.ids = parseIdList(g->ids);
    o.dot_mm = g->dot_mm;
    o.dpi = g->dpi;
    o.polarity = polarityFrom(g->polarity);
    o.page_width_mm = g->page_width_mm;
    const std::string bad = checkSheetOptions(o);
    if (!bad.empty()) throw Exit{exit_code::kBadInput, bad};
    const SheetLayout L = layoutSheet(o);
    if (endsWith(g->out, ".svg")) {
      writeOutput(g->out, sheetSvg(o));
    } else if (endsWith(g->out, ".png")) {
      std::vector<unsigned char> buf;
      if (!cv::imencode(".png", sheetRaster(o), buf)) throw Exit{exit_code::kFailed, g->out + ": PNG encoding failed"};
      writeOutput(g->out, std::string(buf.begin(), buf.end()));
    } else {
      throw Exit{exit_code::kBadInput, "--out " + g->out + ": the file name must end in .svg or .png"};
    }
    std::printf("%s: %zu targets (N = %d, %s), dot %.3g mm, sheet %.0f x %.0f mm; print at 100 %% and check the "
                "%.0f mm scale bar\n",
                g->out.c_str(), o.ids.size(), o.bits, toString(o.scheme), o.dot_mm, L.width_mm, L.height_mm,
                L.scale_bar_length_mm);
  });

  struct Det {
    std::vector<std::string> images;
    int bits = 14;
    std::string scheme = "schneider", polarity = "auto", family = "ring";
    double min_dot = 9, max_dot = 120;
    bool json = false;
  };
  auto d = std::make_shared<Det>();
  CLI::App* det = t->add_subcommand("detect", "Detect and decode targets in images");
  det->add_option("images", d->images, "IMAGE files (8-bit grey or colour, or 16-bit grey)")->required();
  det->add_option("--bits", d->bits, "N code segments: 8, 10, 12, 14 or 16")->capture_default_str();
  det->add_option("--scheme", d->scheme, "schneider or cctdecode")->capture_default_str();
  det->add_option("--polarity", d->polarity, "auto, light or dark")->capture_default_str();
  det->add_option("--family", d->family, "ring (coded targets) or apriltag36h11")->capture_default_str();
  det->add_option("--min-dot-px", d->min_dot, "smallest imaged dot diameter (px)")->capture_default_str();
  det->add_option("--max-dot-px", d->max_dot, "largest imaged dot diameter (px)")->capture_default_str();
  det->add_flag("--json", d->json, "Print JSON");
  det->callback([d] {
    if (!isSupportedBits(d->bits)) throw Exit{exit_code::kBadInput, "--bits " + std::to_string(d->bits) + ": use 8, 10, 12, 14 or 16"};
    DetectorOptions o;
    o.bits = d->bits;
    o.scheme = schemeFrom(d->scheme);
    o.polarity = polarityFrom(d->polarity);
    o.min_dot_diameter_px = d->min_dot;
    o.max_dot_diameter_px = d->max_dot;
    TargetConfig config;
    config.ring = o;
    if (d->family == "ring") config.family = familyOf(o.scheme);
    else if (d->family == "apriltag36h11") config.family = stewart::vision::TargetFamily::AprilTag36h11;
    else throw Exit{exit_code::kBadInput, "--family " + d->family + ": use ring or apriltag36h11"};
    FamilyDetector detector(config);
    nlohmann::json all = nlohmann::json::array();
    int failed = 0;
    for (const std::string& path : d->images) {
      const auto g = stewart::vision::readGrey8(path);
      nlohmann::json img{{"image", path}};
      if (!g.ok) {
        ++failed;
        std::cerr << "stewart: error: " << g.reason << "\n";
        img["error"] = g.reason;
        all.push_back(img);
        continue;
      }
      const auto& ds = detector.detect(g.grey);
      static const stewart::vision::Detections kNone;
      const stewart::vision::Detections& dups = detector.ring() ? detector.ring()->duplicateIds() : kNone;
      nlohmann::json list = nlohmann::json::array(), dup_list = nlohmann::json::array();
      if (!d->json) std::printf("%s: %zu targets\n", path.c_str(), ds.size());
      auto targetJson = [](const stewart::vision::TargetDetection& t) {
        nlohmann::json j = {{"id", t.id}, {"code", t.code}, {"x", t.centre.x()}, {"y", t.centre.y()},
                        {"quality", t.quality}, {"semi_major_px", t.semi_major}, {"semi_minor_px", t.semi_minor},
                        {"angle_deg", rad2deg(t.angle)},
                        {"sigma_px", std::sqrt(0.5 * t.covariance.trace())},
                        {"cov", {t.covariance(0, 0), t.covariance(0, 1), t.covariance(1, 1)}}};
        if (t.has_ellipse)  // the dot's ellipse centre before perspective correction (vision/stereo/eccentricity.hpp)
          j["ellipse"] = {{"x", t.ellipse_centre.x()},
                          {"y", t.ellipse_centre.y()},
                          {"cov", {t.ellipse_covariance(0, 0), t.ellipse_covariance(0, 1), t.ellipse_covariance(1, 1)}}};
        return j;
      };
      for (const auto& t : ds) {
        list.push_back(targetJson(t));
        if (!d->json)
          std::printf("  id %4d  code %6u  x %10.4f  y %10.4f  quality %.3f  axes %.2f %.2f px  angle %.1f deg\n", t.id,
                      t.code, t.centre.x(), t.centre.y(), t.quality, t.semi_major, t.semi_minor, rad2deg(t.angle));
      }
      // One ID read at several places: none of them is returned as a target.
      for (const auto& t : dups) {
        nlohmann::json j = targetJson(t);
        j["duplicate"] = true;
        j["reason"] = "ID " + std::to_string(t.id) + " read at more than one place in this image (a foreign target, "
                      "another N, or two copies): not returned as a target";
        dup_list.push_back(j);
        if (!d->json)
          std::printf("  DUPLICATE id %4d  x %10.4f  y %10.4f  (read at more than one place: withheld)\n", t.id,
                      t.centre.x(), t.centre.y());
      }
      img["targets"] = list;
      if (!dup_list.empty()) img["duplicates"] = dup_list;
      all.push_back(img);
    }
    if (d->json) std::cout << all.dump(2) << "\n";
    if (failed) throw Exit{exit_code::kBadInput, std::to_string(failed) + " image(s) could not be read"};
  });
}

}  // namespace stewart::cli
