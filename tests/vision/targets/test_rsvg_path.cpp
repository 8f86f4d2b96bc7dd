// [V3] test images from an independent path: the generator's SVG sheet
// rasterised by librsvg (rsvg-convert, not our renderer), warped by OpenCV to
// steep camera views, then optics and sensor effects — defocus (disc), motion
// blur, vignetting, uneven light, Bayer mosaic + demosaic, JPEG — and detected.
// Viewing angle as in sweep_view.hpp (plane normal vs the line of sight to the sheet centre).
#include "ring_alias.hpp"
#include "vision/targets/detector.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/sheet.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

using namespace stewart::vision::targets;

namespace {

constexpr double kDpi = 400, kOver = 3;  // raster DPI; warp at 3× the final resolution, then area-reduce

bool haveRsvg() { return std::system("rsvg-convert --version > /dev/null 2>&1") == 0; }

cv::Mat rasteriseWithRsvg(const std::string& svg, const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string in = (dir / ("stewart_v3_" + tag + ".svg")).string(), out = (dir / ("stewart_v3_" + tag + ".png")).string();
  std::ofstream(in) << svg;
  const std::string cmd = "rsvg-convert -b white -d " + std::to_string(kDpi) + " -p " + std::to_string(kDpi) + " -o " +
                          out + " " + in;
  REQUIRE(std::system(cmd.c_str()) == 0);
  cv::Mat g = cv::imread(out, cv::IMREAD_GRAYSCALE);
  std::filesystem::remove(in);
  std::filesystem::remove(out);
  return g;
}

struct Effects {
  double defocus_px, motion_px, vignette, gradient;
  bool bayer;
  int jpeg_quality;
};

// Optics and sensor on a float image in [0, 255] at the final resolution.
cv::Mat camera(cv::Mat f, const Effects& fx, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  if (fx.defocus_px > 0) {  // a uniform disc (geometric defocus), not a Gaussian
    const int r = static_cast<int>(std::ceil(fx.defocus_px));
    cv::Mat k(2 * r + 1, 2 * r + 1, CV_32F, cv::Scalar(0));
    cv::circle(k, {r, r}, static_cast<int>(std::lround(fx.defocus_px)), cv::Scalar(1), cv::FILLED, cv::LINE_AA);
    cv::filter2D(f, f, -1, k / cv::sum(k)[0], {-1, -1}, 0, cv::BORDER_REPLICATE);
  }
  if (fx.motion_px > 0) {
    const int r = static_cast<int>(std::ceil(fx.motion_px));
    cv::Mat k(2 * r + 1, 2 * r + 1, CV_32F, cv::Scalar(0));
    const double a = U(rng) * M_PI;
    cv::line(k, {static_cast<int>(r - fx.motion_px * std::cos(a) / 2), static_cast<int>(r - fx.motion_px * std::sin(a) / 2)},
             {static_cast<int>(r + fx.motion_px * std::cos(a) / 2), static_cast<int>(r + fx.motion_px * std::sin(a) / 2)},
             cv::Scalar(1), 1, cv::LINE_AA);
    cv::filter2D(f, f, -1, k / cv::sum(k)[0], {-1, -1}, 0, cv::BORDER_REPLICATE);
  }
  // Vignetting (cos⁴-like radial fall-off) and a light gradient across the frame.
  const double cx = 0.5 * f.cols, cy = 0.5 * f.rows, rmax2 = cx * cx + cy * cy, ga = U(rng) * 2 * M_PI;
  for (int y = 0; y < f.rows; ++y) {
    float* p = f.ptr<float>(y);
    for (int x = 0; x < f.cols; ++x) {
      const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / rmax2;
      const double grad = 1.0 + fx.gradient * (((x - cx) * std::cos(ga) + (y - cy) * std::sin(ga)) / std::sqrt(rmax2));
      p[x] = static_cast<float>(p[x] * (1.0 - fx.vignette * r2) * grad);
    }
  }
  cv::Mat noise(f.size(), CV_32F);
  cv::randn(noise, 0, 2.0);
  f += noise;
  cv::Mat g8;
  f.convertTo(g8, CV_8U);
  if (fx.bayer) {  // white-balanced grey scene through a BGGR mosaic and OpenCV's demosaic
    cv::Mat raw(g8.size(), CV_8U);
    const double gain[3] = {0.55, 1.0, 0.7};  // B, G, R before white balance
    for (int y = 0; y < g8.rows; ++y)
      for (int x = 0; x < g8.cols; ++x) {
        const int ch = (y % 2 == 0 && x % 2 == 0) ? 0 : (y % 2 == 1 && x % 2 == 1) ? 2 : 1;
        raw.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(g8.at<unsigned char>(y, x) * gain[ch]);
      }
    cv::Mat bgr;
    cv::cvtColor(raw, bgr, cv::COLOR_BayerRG2BGR);  // OpenCV names the pattern from the second row
    std::vector<cv::Mat> ch;
    cv::split(bgr, ch);
    for (int c = 0; c < 3; ++c) ch[static_cast<std::size_t>(c)].convertTo(ch[static_cast<std::size_t>(c)], CV_8U, 1.0 / gain[c]);
    cv::merge(ch, bgr);
    cv::cvtColor(bgr, g8, cv::COLOR_BGR2GRAY);
  }
  if (fx.jpeg_quality > 0) {
    std::vector<unsigned char> buf;
    cv::imencode(".jpg", g8, buf, {cv::IMWRITE_JPEG_QUALITY, fx.jpeg_quality});
    g8 = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
  }
  return g8;
}

}  // namespace

TEST_CASE("rsvg-rasterised sheets, OpenCV-warped to 0-72 deg with optics and sensor effects, decode without wrong IDs") {
  if (!haveRsvg()) {
    WARN("rsvg-convert is not installed: independent-rasteriser test skipped");
    return;
  }
  const cv::Size image(1280, 960);
  const double focal = 1000;
  int expected_le60 = 0, found_le60 = 0, expected_gt60 = 0, found_gt60 = 0, wrong = 0;
  int foreign_reads = 0, foreign_returned = 0, alias_returned = 0;
  std::uint64_t seed = 11;
  for (const int bits : {8, 12, 14, 16}) {
    for (const RingScheme scheme : {RingScheme::Schneider, RingScheme::CctDecode}) {
      for (const Polarity pol : {Polarity::Light, Polarity::Dark}) {
        const RingCodebook book(bits, scheme);
        SheetOptions so;
        so.bits = bits;
        so.scheme = scheme;
        so.polarity = pol;
        so.dot_mm = 4;
        so.page_width_mm = 120;
        std::mt19937_64 pick(seed);
        for (int i = 0; i < 12; ++i) so.ids.push_back(book.ids()[pick() % book.ids().size()]);
        std::sort(so.ids.begin(), so.ids.end());
        so.ids.erase(std::unique(so.ids.begin(), so.ids.end()), so.ids.end());
        REQUIRE(checkSheetOptions(so).empty());
        const SheetLayout L = layoutSheet(so);
        const cv::Mat sheet = rasteriseWithRsvg(sheetSvg(so), std::to_string(seed));
        REQUIRE(!sheet.empty());
        const double px_per_mm = kDpi / 25.4;
        // raster pixel (i, j) covers [i, i+1)·mm/px: its centre, in OpenCV convention, is mm·s − 0.5.
        Eigen::Matrix3d S = Eigen::Matrix3d::Identity();  // mm → raster px
        S(0, 0) = S(1, 1) = px_per_mm;
        S(0, 2) = S(1, 2) = -0.5;
        for (const double view_deg : {0.0, 35.0, 50.0, 60.0, 66.0, 70.0, 72.0}) {
          std::mt19937_64 rng(seed++);
          std::uniform_real_distribution<double> U(0.0, 1.0);
          // Camera looking at the sheet's centre along the line of sight; the sheet
          // turned by view_deg about an axis normal to it, and spun in its plane.
          const Eigen::Vector3d centre_mm(0.5 * L.width_mm, 0.5 * L.height_mm, 0);
          const double spin = U(rng) * 2 * M_PI, axis = U(rng) * 2 * M_PI;
          const double dist = focal * L.width_mm / 900.0;  // the untilted sheet ≈ 900 px wide
          Eigen::Isometry3d c_T_s = Eigen::Isometry3d::Identity();
          c_T_s.linear() = (Eigen::AngleAxisd(view_deg * M_PI / 180, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0)) *
                            Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ())).matrix();
          c_T_s.translation() = Eigen::Vector3d(0, 0, dist) - c_T_s.linear() * centre_mm;
          Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
          K(0, 0) = K(1, 1) = focal;
          K(0, 2) = 0.5 * (image.width - 1);
          K(1, 2) = 0.5 * (image.height - 1);
          const Eigen::Matrix3d H_mm = homographyFromPose(K, c_T_s);  // sheet mm → final image px
          Eigen::Matrix3d O = Eigen::Matrix3d::Identity();            // final px → oversampled px (centres kept)
          O(0, 0) = O(1, 1) = kOver;
          O(0, 2) = O(1, 2) = 0.5 * (kOver - 1);
          const Eigen::Matrix3d W = O * H_mm * S.inverse();  // raster → oversampled image
          cv::Mat Wcv(3, 3, CV_64F);
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) Wcv.at<double>(r, c) = W(r, c);
          cv::Mat big, fin;
          cv::warpPerspective(sheet, big, Wcv, cv::Size(image.width * static_cast<int>(kOver), image.height * static_cast<int>(kOver)),
                              cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(90));
          cv::resize(big, fin, image, 0, 0, cv::INTER_AREA);
          fin.convertTo(fin, CV_32F);
          const Effects fx{U(rng) * 1.2, U(rng) * 2.0, 0.35 * U(rng), 0.3 * U(rng), U(rng) < 0.5,
                           U(rng) < 0.6 ? 80 + static_cast<int>(15 * U(rng)) : 0};
          const cv::Mat img = camera(fin, fx, rng);
          DetectorOptions o;
          o.bits = bits;
          o.scheme = scheme;
          o.polarity = Polarity::Auto;
          RingTargetDetector det(o);
          std::map<int, Eigen::Vector2d> truth;
          for (const auto& [id, c] : L.centres_mm) {
            const Eigen::Vector2d p = applyHomography(H_mm, c);
            if (p.x() > 60 && p.y() > 60 && p.x() < image.width - 60 && p.y() < image.height - 60) truth[id] = p;
          }
          int found = 0;
          for (const auto& d : det.detect(img)) {
            const auto t = truth.find(d.id);
            if (t == truth.end() || (t->second - d.centre).norm() > 1.5) {
              ++wrong;
              std::printf("  WRONG: N=%d %s %s view %.0f deg: ID %d at (%.1f, %.1f) is not a printed target there\n", bits,
                          toString(scheme), toString(pol), view_deg, d.id, d.centre.x(), d.centre.y());
            } else {
              ++found;
            }
          }
          // The same image read with every other N: a printed target may come back
          // only as the identical ring of that N (ring_alias.hpp), never as another ID.
          for (const int n_read : {8, 10, 12, 14, 16}) {
            if (n_read == bits) continue;
            const RingCodebook read_book(n_read, scheme);
            DetectorOptions ox = o;
            ox.bits = n_read;
            RingTargetDetector other(ox);
            ++foreign_reads;
            for (const auto& d : other.detect(img)) {
              int printed = -1;
              for (const auto& [id, p] : truth)
                if ((p - d.centre).norm() < 1.5) printed = id;
              const std::uint32_t seg = printed > 0 ? book.segmentsOf(book.codeOf(printed).value()) : 0;
              if (printed > 0 && test::isGeometricAlias(seg, bits, n_read) &&
                  d.code == test::aliasCode(read_book, seg, bits)) {
                ++alias_returned;
                continue;
              }
              ++foreign_returned;
              std::printf("  FOREIGN: N=%d %s %s view %.0f deg read with N=%d: ID %d at (%.1f, %.1f)\n", bits,
                          toString(scheme), toString(pol), view_deg, n_read, d.id, d.centre.x(), d.centre.y());
            }
          }
          (view_deg <= 60 ? expected_le60 : expected_gt60) += static_cast<int>(truth.size());
          (view_deg <= 60 ? found_le60 : found_gt60) += found;
          if (found < static_cast<int>(truth.size()))
            std::printf("  missed: N=%d %s %s view %.0f deg: %d of %zu (defocus %.2f, motion %.2f px, bayer %d, jpeg %d)\n",
                        bits, toString(scheme), toString(pol), view_deg, found, truth.size(), fx.defocus_px,
                        fx.motion_px, static_cast<int>(fx.bayer), fx.jpeg_quality);
        }
      }
    }
  }
  std::printf("\n  rsvg sheets: <= 60 deg %d of %d decoded (%.2f %%), 66-72 deg %d of %d (%.2f %%), wrong IDs %d\n",
              found_le60, expected_le60, 100.0 * found_le60 / std::max(1, expected_le60), found_gt60, expected_gt60,
              100.0 * found_gt60 / std::max(1, expected_gt60), wrong);
  std::printf("  the same images read with every other N: %d reads, %d foreign IDs returned (%d identical alias rings)\n",
              foreign_reads, foreign_returned, alias_returned);
  CHECK(wrong == 0);
  CHECK(foreign_returned == 0);
  CHECK(found_le60 >= 0.99 * expected_le60);
}
