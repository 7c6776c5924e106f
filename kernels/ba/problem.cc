#include "kernels/ba/problem.h"

#include <cmath>
#include <string>

#include "kernels/common/format.h"

namespace attslam::kernels::ba {

namespace {

bool Finite(double v) {
  return std::isfinite(v);
}

}  // namespace

Status ValidateProblem(const Problem& p) {
  const int nc = static_cast<int>(p.cameras.size());
  const int np = static_cast<int>(p.points.size());
  int free_params = 0;
  for (int c = 0; c < nc; ++c) {
    const Camera& cam = p.cameras[c];
    auto where = [c] { return "camera " + std::to_string(c) + ": "; };  // built only for a message
    if (!cam.q_c_w.coeffs().allFinite() || cam.q_c_w.norm() < 1e-12) {
      return Status::InvalidArgument(where() + "rotation is not a finite non-zero quaternion");
    }
    if (!cam.t_c_w.allFinite()) return Status::InvalidArgument(where() + "translation is not finite");
    const auto& k = cam.intrinsics;
    if (p.model == CameraModel::kPinhole) {
      if (!(k[0] > 0 && k[1] > 0 && Finite(k[0]) && Finite(k[1]) && Finite(k[2]) && Finite(k[3]))) {
        return Status::InvalidArgument(where() +
                                       "pinhole intrinsics (fx, fy, cx, cy) must be finite with fx, fy > 0, got (" +
                                       MessageNumber(k[0]) + ", " + MessageNumber(k[1]) + ", " + MessageNumber(k[2]) +
                                       ", " + MessageNumber(k[3]) + ")");
      }
    } else if (!(Finite(k[0]) && Finite(k[1]) && Finite(k[2]))) {
      return Status::InvalidArgument(where() + "BAL intrinsics (f, k1, k2) must be finite, got (" +
                                     MessageNumber(k[0]) + ", " + MessageNumber(k[1]) + ", " + MessageNumber(k[2]) +
                                     ")");
    }
    if (!cam.fixed) ++free_params;
  }
  for (int j = 0; j < np; ++j) {
    if (!p.points[j].p_w.allFinite()) return Status::InvalidArgument("point " + std::to_string(j) + ": not finite");
    if (!p.points[j].fixed) ++free_params;
  }
  int active = 0;
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    const Observation& o = p.observations[i];
    auto where = [i] { return "observation " + std::to_string(i) + ": "; };
    if (o.camera < 0 || o.camera >= nc) {
      return Status::InvalidArgument(where() + "camera index " + std::to_string(o.camera) + " out of range [0, " +
                                     std::to_string(nc) + ")");
    }
    if (o.point < 0 || o.point >= np) {
      return Status::InvalidArgument(where() + "point index " + std::to_string(o.point) + " out of range [0, " +
                                     std::to_string(np) + ")");
    }
    if (!o.uv.allFinite()) {
      return Status::InvalidArgument(where() + "measurement (" + MessageNumber(o.uv.x()) + ", " +
                                     MessageNumber(o.uv.y()) + ") is not finite");
    }
    if (!(o.information > 0.0) || !Finite(o.information)) {
      return Status::InvalidArgument(where() + "information must be finite and > 0, got " +
                                     MessageNumber(o.information));
    }
    if (!(o.weight >= 0.0) || !Finite(o.weight)) {
      return Status::InvalidArgument(where() + "weight must be finite and >= 0, got " + MessageNumber(o.weight));
    }
    if (!o.outlier) ++active;
  }
  if (free_params == 0) {
    return Status::InvalidArgument("no free parameters: all " + std::to_string(nc) + " cameras and " +
                                   std::to_string(np) + " points are fixed");
  }
  if (active == 0) {
    return Status::InvalidArgument("no active observations (" + std::to_string(p.observations.size()) +
                                   " observations, all outliers)");
  }
  return Status::Ok();
}

}  // namespace attslam::kernels::ba
