#include "runtime/io/euroc.h"

#include <cmath>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "runtime/io/text_file.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;

// Tolerances for a rotation block read from a file with limited digits: orthonormal within 1e-4 (EuRoC's 12
// digits give ~1e-11), and a proper rotation. SE3d then takes the nearest rotation.
constexpr double kRotationTolerance = 1e-4;
// A quaternion printed with 6 decimals has |q| within ~3e-4 of 1; 1e-2 still rejects a shifted column.
constexpr double kQuaternionNormTolerance = 1e-2;

std::string Field(std::string_view s) {
  return "'" + std::string(s) + "'";
}

// sensor.yaml is read with yaml-cpp, not cv::FileStorage. OpenCV 4.6 recognises a YAML file only by a leading
// "%YAML" directive: on the files EuRoC ships, which start with "# General sensor definitions.",
// cv::FileStorage(path, READ) throws "Input file is invalid" (persistence.cpp:692), also with FORMAT_YAML given,
// because the format flag is ignored when reading. yaml-cpp reads those files unchanged, and skips the
// "%YAML:1.0" line that copies made for OpenCV readers (Kimera's, ../shared/data's) put in front.
//
// The document's scalars are converted here, not by yaml-cpp's as<T>() (which reads integers with base
// detection, so "010" would be 8): numbers go through ParseDouble / ParseInt64 (std::from_chars), as in every
// other reader of runtime/io. Every message names the file, the line (yaml-cpp's 0-based mark + 1) and the field.
class SensorYaml {
 public:
  static Result<SensorYaml> Read(const fs::path& path) {
    ATTSLAM_ASSIGN_OR_RETURN(const TextFile file, TextFile::Read(path));  // NotFound / IoError with the path
    std::string text;
    for (const TextLine& line : file.lines()) text += line.text + "\n";
    SensorYaml doc;
    doc.path_ = file.path();
    try {
      doc.root_ = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      return Status::ParseErrorAt(doc.path_, e.mark.is_null() ? 0 : e.mark.line + 1, e.msg + " (yaml-cpp)");
    }
    if (!doc.root_.IsMap()) {
      return doc.ErrorAt(
          doc.root_, "expected a map of sensor fields (camera_model, intrinsics, ...), found " + Describe(doc.root_));
    }
    ATTSLAM_RETURN_IF_ERROR(doc.CheckUniqueKeys(doc.root_));
    return doc;
  }

  const std::string& path() const { return path_; }
  const YAML::Node& root() const { return root_; }

  Status ErrorAt(const YAML::Node& node, std::string_view what) const {
    const YAML::Mark mark = node.Mark();
    return Status::ParseErrorAt(path_, mark.is_null() ? 0 : mark.line + 1, what);
  }

  // The value of `key` in `map`, or an undefined node. `name` is how the key is shown in messages ("T_BS.data").
  static YAML::Node Find(const YAML::Node& map, std::string_view key) {
    for (const auto& entry : map) {
      if (entry.first.IsScalar() && entry.first.Scalar() == key) return entry.second;
    }
    return YAML::Node(YAML::NodeType::Undefined);
  }
  Result<YAML::Node> Require(const YAML::Node& map, std::string_view key, std::string_view name,
                             std::string_view expected) const {
    YAML::Node value = Find(map, key);
    if (!value.IsDefined()) {
      return Status::ParseErrorAt(path_, 0,
                                  "missing field '" + std::string(name) + "' (expected " + std::string(expected) + ")");
    }
    return value;
  }
  Result<std::string> GetString(const YAML::Node& map, std::string_view key, std::string_view name) const {
    ATTSLAM_ASSIGN_OR_RETURN(const YAML::Node v, Require(map, key, name, "a text value"));
    if (!v.IsScalar()) return ErrorAt(v, std::string(name) + ": expected a text value, found " + Describe(v));
    return v.Scalar();
  }
  Result<double> GetNumber(const YAML::Node& map, std::string_view key, std::string_view name) const {
    ATTSLAM_ASSIGN_OR_RETURN(const YAML::Node v, Require(map, key, name, "a number"));
    return Number(v, name);
  }
  Result<long long> GetInteger(const YAML::Node& map, std::string_view key, std::string_view name) const {
    ATTSLAM_ASSIGN_OR_RETURN(const YAML::Node v, Require(map, key, name, "an integer"));
    const std::optional<long long> i = v.IsScalar() ? ParseInt64(v.Scalar()) : std::nullopt;
    if (!i) return ErrorAt(v, std::string(name) + ": expected an integer, found " + Describe(v));
    return *i;
  }
  // A sequence of finite numbers; `count` > 0 requires exactly that many, `what` describes them for messages.
  Result<std::vector<double>> GetNumbers(const YAML::Node& map, std::string_view key, std::string_view name,
                                         std::size_t count, std::string_view what) const {
    ATTSLAM_ASSIGN_OR_RETURN(const YAML::Node v, Require(map, key, name, what));
    if (!v.IsSequence()) {
      return ErrorAt(v, std::string(name) + ": expected a list " + std::string(what) + ", found " + Describe(v));
    }
    if (count > 0 && v.size() != count) {
      return ErrorAt(v, std::string(name) + ": expected " + std::to_string(count) + " numbers " + std::string(what) +
                            ", found " + std::to_string(v.size()));
    }
    std::vector<double> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      ATTSLAM_ASSIGN_OR_RETURN(const double d, Number(v[i], std::string(name) + "[" + std::to_string(i) + "]"));
      out.push_back(d);
    }
    return out;
  }

 private:
  static std::string Describe(const YAML::Node& n) {
    if (n.IsScalar()) return Field(n.Scalar());
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a map";
    return "an empty value";
  }
  Result<double> Number(const YAML::Node& v, std::string_view name) const {
    const std::optional<double> d = v.IsScalar() ? ParseDouble(v.Scalar()) : std::nullopt;
    if (!d || !std::isfinite(*d))
      return ErrorAt(v, std::string(name) + ": expected a finite number, found " + Describe(v));
    return *d;
  }
  // YAML forbids a key twice in one map, but yaml-cpp keeps both and Find would see the first: reject it.
  //
  // The walk is bounded. Aliases make the document a graph, not a tree: "a: &x [*x]" is a list that holds itself
  // (an unbounded walk recurses until the stack overflows), and "b: &y [*x, *x]", "c: &z [*y, *y]", ... double
  // the nodes a walk sees per line (2^n steps for n lines). A sensor.yaml is 3 levels and about 40 nodes, so the
  // limits below stop both long before they cost anything and never touch a real file.
  static constexpr int kMaxDepth = 16;
  static constexpr long kMaxNodes = 10000;
  Status CheckUniqueKeys(const YAML::Node& node) const {
    long nodes = 0;
    return CheckUniqueKeys(node, 0, nodes);
  }
  Status CheckUniqueKeys(const YAML::Node& node, int depth, long& nodes) const {
    if (depth > kMaxDepth) {
      return ErrorAt(node, "nested deeper than " + std::to_string(kMaxDepth) +
                               " levels (an alias inside its own anchor?); a sensor file is 3 levels deep");
    }
    if (++nodes > kMaxNodes) {
      return ErrorAt(node, "more than " + std::to_string(kMaxNodes) +
                               " values (aliases that expand to each other?); a sensor file has about 40");
    }
    if (node.IsSequence()) {
      for (const YAML::Node& item : node) ATTSLAM_RETURN_IF_ERROR(CheckUniqueKeys(item, depth + 1, nodes));
    }
    if (!node.IsMap()) return Status::Ok();
    std::set<std::string> keys;
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) return ErrorAt(entry.first, "expected a plain key, found " + Describe(entry.first));
      if (!keys.insert(entry.first.Scalar()).second) {
        return ErrorAt(entry.first, "duplicate key " + Field(entry.first.Scalar()));
      }
      ATTSLAM_RETURN_IF_ERROR(CheckUniqueKeys(entry.second, depth + 1, nodes));
    }
    return Status::Ok();
  }

  std::string path_;
  YAML::Node root_;
};

Result<SE3d> ParseTbs(const SensorYaml& doc, const YAML::Node& root) {
  ATTSLAM_ASSIGN_OR_RETURN(const YAML::Node tbs, doc.Require(root, "T_BS", "T_BS", "a map with cols, rows, data"));
  if (!tbs.IsMap()) return doc.ErrorAt(tbs, "T_BS: expected a map with cols: 4, rows: 4, data: [16 numbers]");
  ATTSLAM_ASSIGN_OR_RETURN(const long long rows, doc.GetInteger(tbs, "rows", "T_BS.rows"));
  ATTSLAM_ASSIGN_OR_RETURN(const long long cols, doc.GetInteger(tbs, "cols", "T_BS.cols"));
  if (rows != 4 || cols != 4) {
    return doc.ErrorAt(
        tbs, "T_BS: expected a 4x4 matrix, found rows " + std::to_string(rows) + ", cols " + std::to_string(cols));
  }
  ATTSLAM_ASSIGN_OR_RETURN(std::vector<double> d,
                           doc.GetNumbers(tbs, "data", "T_BS.data", 16, "(row-major 4x4 matrix)"));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = d[static_cast<std::size_t>(4 * r + c)];
  }
  const YAML::Node data = SensorYaml::Find(tbs, "data");
  if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    return doc.ErrorAt(data, "T_BS.data: expected the last row 0, 0, 0, 1 of a rigid transform");
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double ortho_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho_error > kRotationTolerance || R.determinant() <= 0) {
    return doc.ErrorAt(data, "T_BS.data: the rotation block is not a rotation (|R^T R - I| = " +
                                 FormatDouble(ortho_error) + ", det " + FormatDouble(R.determinant()) + ")");
  }
  return SE3d::FromMatrix(m);
}

}  // namespace

Result<fs::path> FindEurocMav0(const fs::path& root) {
  std::error_code ec;
  if (!fs::exists(root, ec)) return Status::NotFound(root.string() + ": sequence folder not found");
  if (fs::is_directory(root / "mav0", ec)) return root / "mav0";
  if (fs::is_directory(root / "cam0", ec) || fs::is_directory(root / "state_groundtruth_estimate0", ec)) return root;
  return Status::NotFound(root.string() + ": not a EuRoC/ASL sequence (no mav0/ or cam0/ folder in it)");
}

Result<std::vector<ImageFrame>> ReadEurocImageList(const fs::path& csv_path, const fs::path& data_dir,
                                                   MissingImages missing) {
  ATTSLAM_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(csv_path));
  std::vector<ImageFrame> frames;
  long previous_line = 0;
  for (const TextLine& line : file.lines()) {
    if (IsBlankOrComment(line.text)) continue;
    const std::vector<std::string_view> cols = SplitOn(line.text, ',');
    if (cols.size() != 2) {
      return file.ErrorAt(line.number,
                          "expected 2 columns 'timestamp [ns],filename', found " + std::to_string(cols.size()));
    }
    const std::optional<long long> t = ParseInt64(cols[0]);
    if (!t) return file.ErrorAt(line.number, "expected a timestamp in integer nanoseconds, found " + Field(cols[0]));
    if (cols[1].empty()) return file.ErrorAt(line.number, "empty filename");
    if (!frames.empty() && *t <= frames.back().t_ns) {
      return file.ErrorAt(line.number, "timestamps must increase: " + std::to_string(*t) + " is not after " +
                                           std::to_string(frames.back().t_ns) + " (line " +
                                           std::to_string(previous_line) + ")");
    }
    fs::path image = data_dir / fs::path(std::string(cols[1]));
    std::error_code ec;
    if (missing == MissingImages::kError && !fs::is_regular_file(image, ec)) {
      return Status(StatusCode::kNotFound, file.path() + ":" + std::to_string(line.number) + ": image " +
                                               Field(cols[1]) + " is listed but not found at " + image.string());
    }
    frames.push_back({*t, std::move(image)});
    previous_line = line.number;
  }
  return frames;
}

Result<CameraCalibration> ReadEurocCameraYaml(const fs::path& yaml_path) {
  ATTSLAM_ASSIGN_OR_RETURN(const SensorYaml doc, SensorYaml::Read(yaml_path));
  const YAML::Node& root = doc.root();
  CameraCalibration cam;

  ATTSLAM_ASSIGN_OR_RETURN(const std::string model, doc.GetString(root, "camera_model", "camera_model"));
  if (model != "pinhole") {
    return doc.ErrorAt(
        SensorYaml::Find(root, "camera_model"),
        "camera_model: expected 'pinhole', found " + Field(model) + " (only pinhole cameras are supported)");
  }
  ATTSLAM_ASSIGN_OR_RETURN(std::vector<double> k,
                           doc.GetNumbers(root, "intrinsics", "intrinsics", 4, "[fu, fv, cu, cv]"));
  cam.fx = k[0];
  cam.fy = k[1];
  cam.cx = k[2];
  cam.cy = k[3];

  ATTSLAM_ASSIGN_OR_RETURN(const std::string dist, doc.GetString(root, "distortion_model", "distortion_model"));
  std::string_view expected_coefficients;
  if (dist == "radial-tangential" || dist == "radtan") {
    cam.model = CameraModelType::kPinholeRadtan;
    expected_coefficients = "[k1, k2, p1, p2]";
  } else if (dist == "equidistant" || dist == "equi") {
    cam.model = CameraModelType::kEquidistant;
    expected_coefficients = "[k1, k2, k3, k4]";
  } else {
    return doc.ErrorAt(SensorYaml::Find(root, "distortion_model"),
                       "distortion_model: expected 'radial-tangential' or 'equidistant', found " + Field(dist));
  }
  ATTSLAM_ASSIGN_OR_RETURN(std::vector<double> d, doc.GetNumbers(root, "distortion_coefficients",
                                                                 "distortion_coefficients", 4, expected_coefficients));
  for (std::size_t i = 0; i < 4; ++i) cam.distortion[i] = d[i];

  ATTSLAM_ASSIGN_OR_RETURN(std::vector<double> res,
                           doc.GetNumbers(root, "resolution", "resolution", 2, "[width, height]"));
  for (std::size_t i = 0; i < 2; ++i) {
    if (res[i] != std::floor(res[i]) || res[i] < 1 || res[i] > 1e6) {
      return doc.ErrorAt(SensorYaml::Find(root, "resolution"),
                         "resolution: expected two positive integers [width, height], found " + FormatDouble(res[i]));
    }
  }
  cam.width = static_cast<int>(res[0]);
  cam.height = static_cast<int>(res[1]);

  if (SensorYaml::Find(root, "rate_hz").IsDefined()) {
    ATTSLAM_ASSIGN_OR_RETURN(cam.rate_hz, doc.GetNumber(root, "rate_hz", "rate_hz"));
  }
  if (SensorYaml::Find(root, "T_BS").IsDefined()) {
    ATTSLAM_ASSIGN_OR_RETURN(cam.T_b_c, ParseTbs(doc, root));
  }
  const Status valid = cam.Validate();
  if (!valid.ok()) return Status(valid.code(), doc.path() + ": " + valid.message());
  return cam;
}

Result<Trajectory> ReadEurocGroundTruth(const fs::path& csv_path, StampOrder order) {
  ATTSLAM_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(csv_path));
  Trajectory gt;
  gt.frame = "body";
  gt.source = file.path();
  long previous_line = 0;
  std::size_t columns = 0;
  for (const TextLine& line : file.lines()) {
    if (IsBlankOrComment(line.text)) continue;
    const std::vector<std::string_view> cols = SplitOn(line.text, ',');
    if (cols.size() != 17 && cols.size() != 8) {
      return file.ErrorAt(line.number,
                          "expected 17 columns (timestamp [ns], p xyz, q wxyz, v xyz, bw xyz, ba xyz) "
                          "or 8 (timestamp, p, q), found " +
                              std::to_string(cols.size()));
    }
    if (columns != 0 && cols.size() != columns) {
      return file.ErrorAt(line.number, "expected " + std::to_string(columns) + " columns as in the rows above, found " +
                                           std::to_string(cols.size()));
    }
    columns = cols.size();
    const std::optional<long long> t = ParseInt64(cols[0]);
    if (!t) return file.ErrorAt(line.number, "expected a timestamp in integer nanoseconds, found " + Field(cols[0]));
    double v[7];
    for (std::size_t i = 1; i < cols.size(); ++i) {
      const std::optional<double> x = ParseDouble(cols[i]);
      if (!x || !std::isfinite(*x)) {
        return file.ErrorAt(line.number,
                            "column " + std::to_string(i + 1) + ": expected a finite number, found " + Field(cols[i]));
      }
      if (i <= 7) v[i - 1] = *x;
    }
    if (order == StampOrder::kStrict && !gt.poses.empty() && *t <= gt.poses.back().t_ns) {
      return file.ErrorAt(line.number, "timestamps must increase: " + std::to_string(*t) + " is not after " +
                                           std::to_string(gt.poses.back().t_ns) + " (line " +
                                           std::to_string(previous_line) + ")");
    }
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);  // w, x, y, z
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      return file.ErrorAt(
          line.number, "expected a unit quaternion qw qx qy qz in columns 5-8, its norm is " + FormatDouble(q.norm()));
    }
    gt.poses.push_back({*t, SE3d(q, Eigen::Vector3d(v[0], v[1], v[2]))});
    previous_line = line.number;
  }
  if (gt.poses.empty()) return file.Error("no ground-truth rows (empty trajectory)");
  return gt;
}

Result<EurocSequence> ReadEuroc(const fs::path& root, MissingImages missing) {
  ATTSLAM_ASSIGN_OR_RETURN(fs::path mav0, FindEurocMav0(root));
  const fs::path cam0 = mav0 / "cam0";
  std::error_code ec;
  if (!fs::is_directory(cam0, ec)) return Status::NotFound(cam0.string() + ": camera folder not found");
  EurocSequence seq;
  seq.mav0 = mav0;
  ATTSLAM_ASSIGN_OR_RETURN(seq.camera, ReadEurocCameraYaml(cam0 / "sensor.yaml"));
  ATTSLAM_ASSIGN_OR_RETURN(seq.frames, ReadEurocImageList(cam0 / "data.csv", cam0 / "data", missing));
  if (seq.frames.empty()) {
    return Status::ParseErrorAt((cam0 / "data.csv").string(), 0,
                                "lists no images (a sequence needs at least one frame)");
  }
  const fs::path gt_csv = mav0 / "state_groundtruth_estimate0" / "data.csv";
  if (fs::exists(gt_csv, ec)) {
    ATTSLAM_ASSIGN_OR_RETURN(Trajectory gt, ReadEurocGroundTruth(gt_csv));
    seq.ground_truth = std::move(gt);
  }
  return seq;
}

Result<cv::Mat> EurocSequence::LoadImage(std::size_t i) const {
  ATTSLAM_CHECK(i < frames.size());
  return LoadGrayImage(frames[i].path, {camera.width, camera.height},
                       "resolution in " + (mav0 / "cam0" / "sensor.yaml").string());
}

std::string FormatEurocCameraYaml(const CameraCalibration& camera, std::string_view comment) {
  const auto list = [](const double* v, std::size_t n) {
    std::string s = "[";
    for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
    return s + "]";
  };
  std::string quoted = "\"";
  for (char c : comment) quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  quoted += "\"";

  const Eigen::Matrix4d T = camera.T_b_c.matrix();
  std::string out;
  out += "# General sensor definitions.\n";
  out += "sensor_type: camera\n";
  out += "comment: " + quoted + "\n\n";
  out += "# Sensor extrinsics wrt. the body-frame (camera to body).\n";
  out += "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out += FormatDouble(T(r, c)) + (c < 3 ? ", " : r < 3 ? ",\n         " : "]\n");
  }
  out += "\n# Camera specific definitions.\n";
  out += "rate_hz: " + FormatDouble(camera.rate_hz) + "\n";
  out += "resolution: [" + std::to_string(camera.width) + ", " + std::to_string(camera.height) + "]\n";
  out += "camera_model: pinhole\n";
  const double k[4] = {camera.fx, camera.fy, camera.cx, camera.cy};
  out += "intrinsics: " + list(k, 4) + " #fu, fv, cu, cv\n";
  out += std::string("distortion_model: ") +
         (camera.model == CameraModelType::kEquidistant ? "equidistant" : "radial-tangential") + "\n";
  out += "distortion_coefficients: " + list(camera.distortion.data(), 4) + "\n";
  return out;
}

}  // namespace attslam::io
