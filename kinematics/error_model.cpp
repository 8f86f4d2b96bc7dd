#include "kinematics/error_model.hpp"

#include "kinematics/jacobians.hpp"

#include <Eigen/LU>

namespace stewart {

namespace {

class PaperBlock final : public ParameterBlock {
 public:
  std::string label() const override { return "paper"; }
  int size() const override { return kParams; }
  std::string name(int k) const override { return stewart::parameterName(k); }
  bool isLength(int) const override { return true; }
  void get(const Geometry& g, double* out) const override {
    Eigen::Map<Vec42> z(out);
    z = g.parameters();
  }
  void set(Geometry& g, const double* v) const override {
    const Eigen::Map<const Vec42> z(v);
    g = g.withParameters(z);
  }
  // Eq. 9 right side: J_Pr, [s_riᵀ, −s_riᵀ·R, 1] per leg, the same matrix in r-units.
  void closureJacobian(const LegState& st, const Mat3& R, const LegVector&, double,
                       Eigen::Ref<Eigen::MatrixXd> J) const override {
    Mat6x42 J_Pr;
    jacobianPr(st, R, J_Pr);
    J = J_Pr;
  }
};

class LegScaleBlock final : public ParameterBlock {
 public:
  std::string label() const override { return "leg scale"; }
  int size() const override { return kLegs; }
  std::string name(int k) const override { return "k" + std::to_string(k + 1); }
  bool isLength(int) const override { return false; }
  void get(const Geometry& g, double* out) const override {
    for (int i = 0; i < kLegs; ++i) out[i] = g.k[i];
  }
  void set(Geometry& g, const double* v) const override {
    for (int i = 0; i < kLegs; ++i) g.k[i] = v[i];
  }
  // Leg length S_i + q_i·(1 + k_i): the closure of leg i changes by q_i·δk_i,
  // i.e. q_i/r_a·δk_i in the dimensionless equation (Eq. 2).
  void closureJacobian(const LegState&, const Mat3&, const LegVector& q, double scale,
                       Eigen::Ref<Eigen::MatrixXd> J) const override {
    J.setZero();
    for (int i = 0; i < kLegs; ++i) J(i, i) = q[i] / scale;
  }
};

}  // namespace

std::shared_ptr<const ParameterBlock> paperBlock() {
  static const auto b = std::make_shared<const PaperBlock>();
  return b;
}

std::shared_ptr<const ParameterBlock> legScaleBlock() {
  static const auto b = std::make_shared<const LegScaleBlock>();
  return b;
}

int ErrorModel::size() const {
  int n = 0;
  for (const auto& b : blocks) n += b->size();
  return n;
}

std::string ErrorModel::parameterName(int k) const {
  for (const auto& b : blocks) {
    if (k < b->size()) return b->name(k);
    k -= b->size();
  }
  return "?";
}

bool ErrorModel::isLength(int k) const {
  for (const auto& b : blocks) {
    if (k < b->size()) return b->isLength(k);
    k -= b->size();
  }
  return true;
}

Eigen::VectorXd ErrorModel::parameters(const Geometry& g) const {
  Eigen::VectorXd p(size());
  int o = 0;
  for (const auto& b : blocks) {
    b->get(g, p.data() + o);
    o += b->size();
  }
  return p;
}

Geometry ErrorModel::withParameters(const Geometry& g, const Eigen::VectorXd& p) const {
  Geometry out = g;
  int o = 0;
  for (const auto& b : blocks) {
    b->set(out, p.data() + o);
    o += b->size();
  }
  return out;
}

bool ErrorModel::contains(const std::string& label) const {
  for (const auto& b : blocks)
    if (b->label() == label) return true;
  return false;
}

void ErrorModel::closureJacobian(const LegState& st, const Mat3& R, const LegVector& q, double scale,
                                 Eigen::Ref<Eigen::MatrixXd> J) const {
  int o = 0;
  for (const auto& b : blocks) {
    b->closureJacobian(st, R, q, scale, J.middleCols(o, b->size()));
    o += b->size();
  }
}

std::vector<std::string> errorModelNames() { return {"paper", "paper+scale"}; }

bool makeErrorModel(const std::string& name, ErrorModel& out, std::string* error) {
  out = ErrorModel{};
  out.name = name;
  out.blocks = {paperBlock()};
  if (name == "paper") return true;
  if (name == "paper+scale") {
    out.blocks.push_back(legScaleBlock());
    return true;
  }
  if (error) *error = "unknown error model '" + name + "': use 'paper' (42 parameters) or 'paper+scale' (48)";
  return false;
}

std::vector<std::shared_ptr<const ParameterBlock>> candidateExtensions(const ErrorModel& model) {
  std::vector<std::shared_ptr<const ParameterBlock>> out;
  if (!model.contains("leg scale")) out.push_back(legScaleBlock());
  return out;
}

bool modelJacobian(const ErrorModel& model, const Geometry& g, const Pose& pose, const LegVector& q, double scale,
                   Eigen::Ref<Eigen::MatrixXd> G, double min_rcond) {
  PoseLinearisation lin;
  if (!linearise(g, pose, scale, lin, min_rcond)) return false;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_Pr(6, model.size());
  model.closureJacobian(lin.st, lin.R, q, scale, J_Pr);
  G = lin.lu.solve(J_Pr);  // J_Sr⁻¹·J_Pr (Eq. 12)
  return true;
}

}  // namespace stewart
