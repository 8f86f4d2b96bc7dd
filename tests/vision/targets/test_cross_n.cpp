// [V3] foreign targets: a target printed with another number of segments must
// never be returned as a valid ID (its ring's geometry rejects it), and one ID
// read at two places in one image is reported, never returned silently.
#include "foreign_view.hpp"
#include "random_view.hpp"
#include "ring_alias.hpp"
#include "vision/targets/detector.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/ring_geometry.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <random>

using namespace stewart::vision::targets;
using stewart::vision::targets::test::isGeometricAlias;
using stewart::vision::targets::test::patternTransitions;
using stewart::vision::targets::test::renderView;
using stewart::vision::targets::test::ViewSpec;

namespace {

constexpr double kTwoPi = 6.283185307179586;

}  // namespace

TEST_CASE("segment-grid geometry: the transitions of N-segment arcs fit N and reject other N") {
  const RingCodebook b8(8, RingScheme::CctDecode);
  int aliases = 0, rejected = 0;
  for (const std::uint32_t c : b8.codes()) {
    const auto a = patternTransitions(b8.segmentsOf(c), 8);
    CHECK(checkSegmentGeometry(a, 8) == nullptr);
    if (isGeometricAlias(b8.segmentsOf(c), 8, 12)) {
      ++aliases;
      CHECK(checkSegmentGeometry(a, 12) == nullptr);
    } else {
      ++rejected;
      CHECK(checkSegmentGeometry(a, 12) != nullptr);
    }
  }
  // 8-bit arcs on the 90° grid (quarters): 4 of the 34 CCTDecode codes are 12-bit rings as well.
  CHECK(aliases == 4);
  CHECK(rejected == 30);
  // Noise of 0.04 segment on every transition still fits.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.04 * kTwoPi / 14);
  const RingCodebook b14(14, RingScheme::Schneider);
  for (int id = 1; id <= b14.size(); id += 7) {
    auto a = patternTransitions(b14.segmentsOf(b14.codeOf(id).value()), 14);
    for (double& x : a) x = std::fmod(x + 0.3 + noise(rng) + kTwoPi, kTwoPi);
    CHECK(checkSegmentGeometry(a, 14) == nullptr);
  }
}

TEST_CASE("8-bit targets are never returned under --bits 12, in either scheme, at any view") {
  int views = 0, returned = 0, alias_views = 0, alias_returned_other = 0;
  for (const RingScheme scheme : {RingScheme::Schneider, RingScheme::CctDecode}) {
    const RingCodebook b8(8, scheme), b12(12, scheme);
    DetectorOptions o;
    o.bits = 12;
    o.scheme = scheme;
    o.min_dot_diameter_px = 8;
    RingTargetDetector det(o);
    std::uint64_t seed = 1;
    for (const int id : b8.ids()) {
      const std::uint32_t seg = b8.segmentsOf(b8.codeOf(id).value());
      const bool alias = isGeometricAlias(seg, 8, 12);
      for (const double tilt_deg : {0.0, 30.0, 50.0, 62.0, 68.0, 72.0, 75.0}) {
        for (const double dot : {14.0, 26.0}) {
          ViewSpec s;
          s.id = id;
          s.light = (seed % 2) == 0;
          s.dot_diameter_px = dot;
          s.tilt_rad = tilt_deg * kTwoPi / 360;
          s.blur_sigma_px = 0.5 + 0.1 * static_cast<double>(seed % 5);
          s.focal_px = seed % 3 == 0 ? 900 : 2400;
          s.seed = seed++;
          const auto v = renderView(b8, s);
          ++views;
          alias_views += alias;
          for (const auto& d : det.detect(v.image)) {
            if (alias) {  // the same ring as a 12-bit code: only that code may be read
              const std::uint32_t want = test::aliasCode(b12, seg, 8);
              alias_returned_other += d.code != want;
              continue;
            }
            ++returned;
            UNSCOPED_INFO(toString(scheme) << " 8-bit ID " << id << " at " << tilt_deg << " deg, dot " << dot
                                           << " px, read as 12-bit ID " << d.id);
          }
        }
      }
    }
  }
  std::printf("\n  8-bit targets under N = 12: %d views (%d of geometric aliases), %d returned as 12-bit IDs\n", views,
              alias_views, returned);
  CHECK(returned == 0);
  CHECK(alias_returned_other == 0);
}

TEST_CASE("targets of every other N are rejected by their geometry (all scheme and N pairs)") {
  std::mt19937_64 rng(20261215);
  int views = 0, returned = 0, aliases = 0;
  for (const RingScheme scheme : {RingScheme::Schneider, RingScheme::CctDecode}) {
    for (const int n_true : {8, 10, 12, 14, 16}) {
      const RingCodebook book(n_true, scheme);
      for (const int n_read : {8, 10, 12, 14, 16}) {
        if (n_read == n_true) continue;
        DetectorOptions o;
        o.bits = n_read;
        o.scheme = scheme;
        RingTargetDetector det(o);
        for (int i = 0; i < 12; ++i) {
          const int id = book.ids()[rng() % book.ids().size()];
          if (isGeometricAlias(book.segmentsOf(book.codeOf(id).value()), n_true, n_read)) { ++aliases; continue; }
          ViewSpec s;
          s.bits = n_true;
          s.id = id;
          s.light = rng() % 2;
          s.dot_diameter_px = 16 + static_cast<double>(rng() % 20);
          s.tilt_rad = static_cast<double>(rng() % 73) * kTwoPi / 360;
          s.blur_sigma_px = 0.5 + 0.1 * static_cast<double>(rng() % 6);
          s.seed = rng();
          const auto v = renderView(book, s);
          ++views;
          for (const auto& d : det.detect(v.image)) {
            ++returned;
            UNSCOPED_INFO(toString(scheme) << " N=" << n_true << " ID " << id << " read as N=" << n_read << " ID "
                                           << d.id << " (tilt " << s.tilt_rad * 360 / kTwoPi << " deg)");
          }
        }
      }
    }
  }
  std::printf("  other-N targets: %d views, %d returned (%d sampled codes skipped as geometric aliases)\n", views,
              returned, aliases);
  CHECK(returned == 0);
}

TEST_CASE("foreign targets of the seeded sweep: ring pieces beside a foreign dot, steep and blurred views") {
  // Views of bench/sweep_foreign_targets (foreign_view.hpp) that returned a foreign
  // ID before: code segments of 16-bit targets read as N = 12 IDs 1 and 9 (one
  // seen at 0.7°), 8-bit targets at 57–75° read as N = 12 (cctdecode 8-bit ID 7 as
  // ID 15, the case) and N = 14 — then 400 further views of the sweep.
  std::vector<int> views = {43, 976, 1446, 2147, 3071, 3555, 4933, 6383, 7837, 9075,
                            9220, 9339, 9879, 10149, 12499, 12817, 16108, 16594, 19238};
  for (int i = 20000; i < 20400; ++i) views.push_back(i);
  int returned = 0, checked = 0;
  for (const int i : views) {
    const test::ForeignView f = test::foreignView(i);
    const RingCodebook book(f.n_true, f.scheme), read_book(f.n_read, f.scheme);
    const std::uint32_t seg = book.segmentsOf(book.codeOf(f.spec.id).value());
    const bool alias = isGeometricAlias(seg, f.n_true, f.n_read);
    DetectorOptions o;
    o.bits = f.n_read;
    o.scheme = f.scheme;
    o.polarity = f.polarity;
    o.min_dot_diameter_px = 6;
    RingTargetDetector det(o);
    ++checked;
    for (const auto& d : det.detect(f.view.image)) {
      if (alias && d.code == test::aliasCode(read_book, seg, f.n_true)) continue;
      ++returned;
      UNSCOPED_INFO("view " << i << ": " << toString(f.scheme) << " N=" << f.n_true << " ID " << f.spec.id
                            << " read as N=" << f.n_read << " ID " << d.id << " at " << f.spec.view_rad * 180 / M_PI
                            << " deg");
    }
  }
  std::printf("  foreign sweep views: %d checked, %d returned a foreign ID\n", checked, returned);
  CHECK(returned == 0);
}

TEST_CASE("one ID at two places in one image is withheld and reported as a duplicate") {
  const cv::Mat img = test::duplicateIdScene();
  DetectorOptions o;
  o.bits = 12;
  o.scheme = RingScheme::CctDecode;
  RingTargetDetector det(o);
  const auto& ds = det.detect(img);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].id == 33);
  REQUIRE(det.duplicateIds().size() == 2);
  CHECK(det.duplicateIds()[0].id == 15);
  CHECK(det.duplicateIds()[1].id == 15);
  CHECK(det.duplicateIds()[0].centre.x() < det.duplicateIds()[1].centre.x());
  CHECK(det.rejects().duplicate_id == 2);
  // The next image without the duplicate returns the ID again.
  cv::Mat one = img.clone();
  one(cv::Rect(240, 0, 160, 200)).setTo(215);
  const auto& ds2 = det.detect(one);
  CHECK(ds2.size() == 2);
  CHECK(det.duplicateIds().empty());
  CHECK(det.rejects().duplicate_id == 0);
}
