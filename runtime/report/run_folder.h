// Reading a folder `attslam run` wrote, for `attslam report`: what the page needs of each run, as JSON.
//
// A run folder is recognised by its stats.json (written last, so its presence means the run's outputs are all
// there, slam/run.h) with "format": "attslam-run" and a "format_version" this reader knows (slam::kRunFormatVersion;
// older runs, written before the report existed, have none). Then frames.csv (required), ate.csv (required; the
// header alone without ground truth) and the saliency overlays stats.json lists. A trace file, if any, is not
// read. Each error names the file and what was expected.
//
// The JSON given to the page (html_report.h) per run:
//   label, dir, stats (stats.json as written),
//   metrics: {mean_tracking_ms, keyframes, tracked_ratio, ate_rmse_m, beta}   eval::ParseRunStats's reading, the
//            same as `attslam compare`'s (stats.json lacking one of its required fields is an error)
//   frames: {index, t_s, state, tracked, keyframe, orb_ms, matching_ms, pose_ms, keyframe_ms, mapping_ms,
//            saliency_ms, total_ms, dropped_before, latency_ms, map_keyframes, map_points}   one array per column,
//            null for an empty field
//   ate:    {t_s, gt_x, gt_y, gt_z, est_x, est_y, est_z, error_m}   empty arrays without ground truth
//   overlays: [{frame, src}]   src a data: URI of the JPEG, so the page needs no other file
// Times t_s are seconds from the run's first frame.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "kernels/common/status.h"

namespace attslam::report {

Result<nlohmann::json> ReadRunFolder(const std::filesystem::path& dir);

// RFC 4648 base64 (with padding), for the data: URIs.
std::string Base64(std::string_view bytes);

}  // namespace attslam::report
