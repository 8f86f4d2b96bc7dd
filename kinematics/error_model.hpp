// Error models: which geometric parameters the identification estimates.
//
// The paper's model (§2, Eq. 9–12) has 42 parameters δζ = [δB_i, δA_i, δS_i];
// an ErrorModel is that block followed by optional extension blocks (here:
// per-leg actuator scale factors k_i, leg length = S_i + q_i·(1 + k_i)). Each
// block supplies its columns of J_P — the derivative of the loop closure of
// Eq. 1 (leg length residual, divided by r_a as in Eq. 2) with respect to its
// parameters — and the solver forms δX_r = J_Sr⁻¹·J_Pr·δp_r (Eq. 12) for any
// model without knowing what the parameters mean. A new term (joint offsets, a
// thermal expansion) is one more ParameterBlock; the solver is not touched.
#pragma once

#include "kinematics/geometry.hpp"
#include "kinematics/inverse_kinematics.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace stewart {

/// One group of identified parameters.
class ParameterBlock {
 public:
  virtual ~ParameterBlock() = default;
  virtual std::string label() const = 0;         ///< e.g. "leg scale"
  virtual int size() const = 0;
  virtual std::string name(int k) const = 0;     ///< e.g. "B1.z", "k3"
  /// true: a length in mm (divided by r_a in the dimensionless model, Eq. 2);
  /// false: dimensionless (a scale factor), never divided.
  virtual bool isLength(int k) const = 0;
  virtual void get(const Geometry& g, double* out) const = 0;
  virtual void set(Geometry& g, const double* v) const = 0;
  /// Columns of J_Pr (6 × size()) at a leg state: row i is ∂(closure of leg i)/∂p,
  /// lengths in units of `scale` (r_a, or 1 for the dimensional model).
  virtual void closureJacobian(const LegState& st, const Mat3& R, const LegVector& q, double scale,
                               Eigen::Ref<Eigen::MatrixXd> J) const = 0;
};

/// δB_i, δA_i, δS_i in the order of Eq. 11 (the paper's 42 parameters).
std::shared_ptr<const ParameterBlock> paperBlock();
/// k_i, leg length = S_i + q_i·(1 + k_i): ∂/∂k_i = q_i (an encoder scale error).
std::shared_ptr<const ParameterBlock> legScaleBlock();

struct ErrorModel {
  std::string name = "paper";
  std::vector<std::shared_ptr<const ParameterBlock>> blocks;

  int size() const;
  std::string parameterName(int k) const;
  bool isLength(int k) const;
  Eigen::VectorXd parameters(const Geometry& g) const;
  Geometry withParameters(const Geometry& g, const Eigen::VectorXd& p) const;
  bool contains(const std::string& block_label) const;
  /// Stacked J_Pr of one pose (6 × size()).
  void closureJacobian(const LegState& st, const Mat3& R, const LegVector& q, double scale,
                       Eigen::Ref<Eigen::MatrixXd> J) const;
};

/// "paper" (42) or "paper+scale" (48). Returns false and says why for other names.
bool makeErrorModel(const std::string& name, ErrorModel& out, std::string* error = nullptr);
/// The names makeErrorModel accepts, for help texts.
std::vector<std::string> errorModelNames();

/// Extension blocks the model check tries when the residuals exceed the noise
/// (the blocks of the richest model that `model` lacks).
std::vector<std::shared_ptr<const ParameterBlock>> candidateExtensions(const ErrorModel& model);

/// The error model of one pose: G = J_Sr⁻¹·J_Pr (6 × model.size(), Eq. 12) at
/// `pose` with actuator readings q. False when J_Sr is singular.
bool modelJacobian(const ErrorModel& model, const Geometry& g, const Pose& pose, const LegVector& q, double scale,
                   Eigen::Ref<Eigen::MatrixXd> G, double min_rcond = 1e-12);

}  // namespace stewart
