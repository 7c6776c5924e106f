// Links one layer alone (attslam::core): an SE(3) round trip.
#include <cmath>
#include <cstdio>

#include "runtime/core/lie.h"

int main() {
  const attslam::SE3d T = attslam::SE3d::Exp((Eigen::Matrix<double, 6, 1>() << 0.1, 0.2, 0.3, 0.01, 0.02, 0.03).finished());
  const double error = (T * T.inverse()).Log().norm();
  std::printf("consumer_core: |log(T T^-1)| = %g\n", error);
  return error < 1e-12 ? 0 : 1;
}
