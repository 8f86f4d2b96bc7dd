// Eccentricity of circular targets: under perspective the centre of the imaged
// ellipse of a circle is not the image of the circle's centre. For a circle of
// radius ρ with centre X and unit normal n (camera frame) the image conic is
// C = H⁻ᵀ·diag(1, 1, −ρ²)·H⁻¹ with H = [u v X] (u, v a basis of the plane); its
// centre, the pole of the line at infinity, is the image of the ray
//     c = X − (ρ²/X_z)·(ẑ − n_z·n)                       (sign of n irrelevant)
// so the offset is ≈ ρ_px²·sin(tilt)/f px: 0.01–0.03 px for the reference rig's
// 10 mm dots at 1.56 m, as large as the detector's noise. The detector's own
// correction (the ring's concentric edges, [V1]) needs no geometry but adds the
// ring's edge noise; here the plane comes from the triangulated cluster, whose
// normal is known to ~1e-4 rad, so the correction adds no noise.
#pragma once

#include "vision/stereo/target_layout.hpp"
#include "vision/stereo/triangulation.hpp"

namespace stewart::vision {

/// Ray (camera frame, not normalised) of the imaged ellipse's centre of the circle (X, n, ρ).
Eigen::Vector3d ellipseCentreRay(const Eigen::Vector3d& X, const Eigen::Vector3d& n, double rho);

/// Offset (px) of the imaged ellipse's centre from the projected circle centre, through the full camera model.
Vec2 eccentricityPx(const CameraIntrinsics& cam, const Eigen::Vector3d& X, const Eigen::Vector3d& n, double rho);

/// Buffers of triangulateTargets (reused: no allocation after warm-up).
struct EccentricityWork {
  Detections left, right;
};

/// Triangulation of a layout's targets with their eccentricity corrected: triangulate
/// (`centre`), fit each cluster's plane through its triangulated targets (≥ 3,
/// not collinear; every target is taken to lie flat in its cluster's plane), move
/// each detection that has an ellipse (TargetDetection::has_ellipse) from its
/// ellipse centre to the image of the circle's centre, triangulate again. Targets
/// of a cluster without a plane, targets outside the layout and detections without
/// an ellipse keep `centre`. Without a dot diameter in the layout or with
/// o.correct_eccentricity false this is triangulate().
void triangulateTargets(const StereoRig& rig, const TargetLayout& layout, const Detections& left,
                        const Detections& right, const TriangulationOptions& o, EccentricityWork& work,
                        std::vector<TriangulatedPoint>& out);

}  // namespace stewart::vision
