#include "kinematics/robust_loss.hpp"

namespace stewart {

const char* toString(RobustLoss l) {
  switch (l) {
    case RobustLoss::None: return "none";
    case RobustLoss::Huber: return "huber";
    case RobustLoss::Cauchy: return "cauchy";
  }
  return "?";
}

bool parseRobustLoss(const std::string& t, RobustLoss& out) {
  for (RobustLoss l : {RobustLoss::None, RobustLoss::Huber, RobustLoss::Cauchy})
    if (t == toString(l)) {
      out = l;
      return true;
    }
  return false;
}

}  // namespace stewart
