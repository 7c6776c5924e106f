// Bundle Adjustment in the Large (Agarwal et al., ECCV 2010) problem files.
//
//   num_cameras num_points num_observations
//   camera_index point_index x y            one line per observation (pixels, origin at the image centre, y up)
//   9 values per camera: angle-axis rotation (3), translation (3), f, k1, k2
//   3 values per point
// The rotation and translation map world to camera (P = R X + t, the camera looks down -z); the problem is
// CameraModel::kBal with information 1 and weight 1 on every observation, so its cost is Ceres's
// 0.5 sum |r|^2. Nothing is rescaled or normalised.
#pragma once

#include <string>

#include "kernels/ba/problem.h"
#include "kernels/common/status.h"

namespace attslam::kernels::ba {

// Errors name the file and line: a truncated file, counts that do not match the data (indices out of range,
// an observation line without 4 values, data after the last point), non-numeric or non-finite values.
Result<Problem> ReadBalProblem(const std::string& path);

// Writes a kBal problem in the same format (17 significant digits), e.g. the result of a solve.
Status WriteBalProblem(const std::string& path, const Problem& problem);

}  // namespace attslam::kernels::ba
