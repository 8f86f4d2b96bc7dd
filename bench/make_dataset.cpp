// make_dataset: writes a synthetic dataset of N calibration rows (and M held-out rows) in the CSV
// format of kinematics/dataset.hpp, for measuring `stewart identify` on large inputs
// (bench/bench_identify_sizes.sh). The rig is kinematics/synthetic_rig.hpp's: the reference
// platform with seeded uniform errors on the 42 parameters, Halton poses, Gaussian measurement noise.
//   make_dataset N OUT.csv [VALIDATION] [SEED]
#include "kinematics/dataset.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/synthetic_rig.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: make_dataset N OUT.csv [VALIDATION] [SEED]\n");
    return 2;
  }
  stewart::SyntheticRigOptions opt;
  opt.poses = std::atoi(argv[1]);
  opt.validation = argc > 3 ? std::atoi(argv[3]) : 0;
  opt.seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  if (opt.poses < 7) {
    std::fprintf(stderr, "make_dataset: N must be >= 7\n");
    return 2;
  }
  const stewart::Geometry nominal = stewart::loadGeometry(std::string(STEWART_CONFIG_DIR) + "/platforms/reference.yaml");
  const stewart::SyntheticRig rig = stewart::makeSyntheticRig(nominal, opt);
  if (!rig.failure.empty()) {
    std::fprintf(stderr, "make_dataset: %s\n", rig.failure.c_str());
    return 1;
  }
  stewart::Dataset d;
  d.calibration = rig.calibration;
  d.validation = rig.validation;
  std::ofstream(argv[2]) << stewart::datasetToCsv(d);
  std::printf("%s: %zu calibration + %zu validation rows\n", argv[2], d.calibration.size(), d.validation.size());
  return 0;
}
