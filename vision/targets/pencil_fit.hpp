// Gauss–Newton fit of the pencil of concentric plane circles' images to ring
// edge points in a dot's ellipse-normalised frame (detector internals).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace stewart::vision::targets {

// Gauss–Newton fit of the pencil C(ρ) = C₁ − (ρ² − 1)·m·mᵀ of concentric plane
// circles to edge points q (ellipse-normalised frame) at plane radii rho (units
// of r); m starts from its value on entry. false: ill-conditioned (arcs too short).
bool fitPencil(const std::vector<Eigen::Vector2d>& pts, const std::vector<double>& rhos, Eigen::Vector3d& m,
               Eigen::Matrix3d& JtJ, double& ss);

}  // namespace stewart::vision::targets
