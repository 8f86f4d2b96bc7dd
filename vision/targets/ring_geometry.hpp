// The ring's own geometry, read from its angular profile: where the filled arcs
// begin and end, and whether those transitions sit on the boundaries of N equal
// segments. A target printed with another number of segments (e.g. an 8-bit
// target read with N = 12) can give a clean two-level split and a valid N-bit
// code (CCTDecode has no parity at all); its arcs, though, are multiples of
// 360°/8, not of 360°/12, so its transitions fall between the N-segment grid's
// boundaries. Pure arithmetic on angles: no images here.
//
// Limit: a pattern whose every transition lies on both grids (e.g. the 8-bit
// arcs of 90°, 180°, 270°, which are also 3, 6, 9 segments of N = 12) is the same
// physical ring under both N and cannot be told apart by any reading of it.
#pragma once

#include <vector>

namespace stewart::vision::targets {

/// Angles (radians, [0, 2π)) where a closed profile of `m` samples, sample j at
/// angle 2π·(j + offset)/m, crosses `level` (linear interpolation between samples).
void profileTransitions(const float* profile, int m, double offset, double level, std::vector<double>& angles);

/// Residuals of transition angles to the grid of N equal segments whose phase
/// best fits them (circular mean), in units of one segment (360°/N).
struct SegmentGridFit {
  double rms = 0;        ///< RMS residual of the transitions to the grid (segments)
  double max_abs = 0;    ///< largest residual (segments)
  double max_arc = 0;    ///< largest distance of an arc's width (between consecutive transitions) to a whole number of segments
  double phase = 0;      ///< best grid phase (radians)
};
SegmentGridFit fitSegmentGrid(const std::vector<double>& angles, int bits);

/// Tolerances of checkSegmentGeometry() (units of one segment of the N read).
struct SegmentGeometryLimits {
  double max_residual = 0.2;  ///< every transition within this of a boundary
  double max_arc = 0.25;      ///< every arc within this of a whole number of segments
  /// Another supported N' explains the transitions clearly better: its RMS (in
  /// angle) is below this fraction of N's, while N's exceeds `noise_floor`.
  double other_ratio = 0.5, noise_floor = 0.06;
};

/// nullptr when the transitions are those of an N-segment ring; otherwise why not.
const char* checkSegmentGeometry(const std::vector<double>& angles, int bits, const SegmentGeometryLimits& limits = {});

}  // namespace stewart::vision::targets
