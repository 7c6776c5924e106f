#include "runtime/io/settings.h"

#include <cmath>
#include <exception>

#include <opencv2/core/persistence.hpp>

#include "runtime/io/text_file.h"

namespace attslam::io {
namespace {

namespace fs = std::filesystem;

// Typed access to a cv::FileStorage with messages naming the file and the field.
class SettingsFile {
 public:
  SettingsFile(const cv::FileStorage& fs, std::string path) : fs_(fs), path_(std::move(path)) {}

  Status Error(std::string_view what) const { return Status::ParseError(path_ + ": " + std::string(what)); }

  bool Has(const std::string& key) const { return !fs_[key].empty() && !fs_[key].isNone(); }

  Result<double> Number(const std::string& key) const {
    const cv::FileNode n = fs_[key];
    if (n.empty() || n.isNone()) return Error("missing field " + key + " (a number)");
    if (!n.isReal() && !n.isInt()) return Error(key + ": expected a number, found " + Describe(n));
    const double v = n.real();
    if (!std::isfinite(v)) return Error(key + ": expected a finite number, found " + FormatDouble(v));
    return v;
  }
  Result<double> NumberOr(const std::string& key, double fallback) const {
    if (!Has(key)) return fallback;
    return Number(key);
  }
  Result<int> Integer(const std::string& key) const {
    const cv::FileNode n = fs_[key];
    if (n.empty() || n.isNone()) return Error("missing field " + key + " (an integer)");
    // ORB-SLAM2 reads these with (int), so 1000.0 is accepted as 1000; 1000.5 is not an integer.
    const bool integral = n.isInt() || (n.isReal() && std::floor(n.real()) == n.real() && std::abs(n.real()) < 2e9);
    if (!integral) return Error(key + ": expected an integer, found " + Describe(n));
    return n.isInt() ? static_cast<int>(n) : static_cast<int>(n.real());
  }
  Result<std::string> Text(const std::string& key) const {
    const cv::FileNode n = fs_[key];
    if (n.empty() || n.isNone()) return Error("missing field " + key + " (a string)");
    if (!n.isString()) return Error(key + ": expected a string, found " + Describe(n));
    return n.string();
  }

 private:
  static std::string Describe(const cv::FileNode& n) {
    if (n.isString()) return "the string '" + n.string() + "'";
    if (n.isReal() || n.isInt()) return FormatDouble(n.real());
    if (n.isSeq()) return "a sequence";
    if (n.isMap()) return "a map";
    return "an empty value";
  }

  const cv::FileStorage& fs_;
  std::string path_;
};

Result<Settings> ReadSettings(const cv::FileStorage& storage, const std::string& path,
                              std::optional<ImageSize> dataset_size) {
  const SettingsFile f(storage, path);
  Settings s;
  s.path = path;
  CameraCalibration& cam = s.camera;

  // ORB-SLAM3 1.0 files put the intrinsics of the first camera under "Camera1.".
  std::string cp = "Camera.";
  if (f.Has("File.version")) {
    ATTSLAM_ASSIGN_OR_RETURN(const std::string version, f.Text("File.version"));
    if (version != "1.0") return f.Error("File.version: expected \"1.0\", found \"" + version + "\"");
    cp = "Camera1.";
  }

  std::string type = "PinHole";
  if (f.Has("Camera.type")) {
    ATTSLAM_ASSIGN_OR_RETURN(type, f.Text("Camera.type"));
  }
  if (type == "PinHole") {
    cam.model = CameraModelType::kPinholeRadtan;
  } else if (type == "KannalaBrandt8") {
    cam.model = CameraModelType::kEquidistant;
  } else {
    return f.Error("Camera.type: expected \"PinHole\" or \"KannalaBrandt8\", found \"" + type + "\"");
  }

  ATTSLAM_ASSIGN_OR_RETURN(cam.fx, f.Number(cp + "fx"));
  ATTSLAM_ASSIGN_OR_RETURN(cam.fy, f.Number(cp + "fy"));
  ATTSLAM_ASSIGN_OR_RETURN(cam.cx, f.Number(cp + "cx"));
  ATTSLAM_ASSIGN_OR_RETURN(cam.cy, f.Number(cp + "cy"));
  if (cam.model == CameraModelType::kPinholeRadtan) {
    ATTSLAM_ASSIGN_OR_RETURN(cam.distortion[0], f.Number(cp + "k1"));
    ATTSLAM_ASSIGN_OR_RETURN(cam.distortion[1], f.Number(cp + "k2"));
    ATTSLAM_ASSIGN_OR_RETURN(cam.distortion[2], f.Number(cp + "p1"));
    ATTSLAM_ASSIGN_OR_RETURN(cam.distortion[3], f.Number(cp + "p2"));
    ATTSLAM_ASSIGN_OR_RETURN(const double k3, f.NumberOr(cp + "k3", 0.0));
    if (k3 != 0.0) {
      return Status::Unsupported(path + ": " + cp + "k3 = " + FormatDouble(k3) +
                                 ": the radial-tangential model here has k1 k2 p1 p2 only, so k3 must be 0 or absent");
    }
  } else {
    for (int i = 0; i < 4; ++i) {
      ATTSLAM_ASSIGN_OR_RETURN(cam.distortion[static_cast<std::size_t>(i)], f.Number(cp + "k" + std::to_string(i + 1)));
    }
  }

  const bool has_w = f.Has("Camera.width");
  const bool has_h = f.Has("Camera.height");
  if (has_w != has_h)
    return f.Error(std::string("missing field ") + (has_w ? "Camera.height" : "Camera.width") +
                   " (the other one is given)");
  if (has_w) {
    ATTSLAM_ASSIGN_OR_RETURN(cam.width, f.Integer("Camera.width"));
    ATTSLAM_ASSIGN_OR_RETURN(cam.height, f.Integer("Camera.height"));
    s.image_size_from_file = true;
    if (dataset_size && !(*dataset_size == ImageSize{cam.width, cam.height})) {
      return Status::InvalidArgument(path + ": Camera.width x Camera.height = " + std::to_string(cam.width) + "x" +
                                     std::to_string(cam.height) + " but the dataset's images are " +
                                     std::to_string(dataset_size->width) + "x" + std::to_string(dataset_size->height));
    }
  } else if (dataset_size) {
    cam.width = dataset_size->width;
    cam.height = dataset_size->height;
  } else {
    return f.Error(
        "missing fields Camera.width and Camera.height; without them the image size must come from the "
        "dataset (pass dataset_size)");
  }
  ATTSLAM_ASSIGN_OR_RETURN(cam.rate_hz, f.NumberOr("Camera.fps", 0.0));
  if (f.Has("Camera.RGB")) {
    ATTSLAM_ASSIGN_OR_RETURN(const int rgb, f.Integer("Camera.RGB"));
    if (rgb != 0 && rgb != 1) return f.Error("Camera.RGB: expected 0 (BGR) or 1 (RGB), found " + std::to_string(rgb));
    s.rgb = rgb == 1;
  }

  ATTSLAM_ASSIGN_OR_RETURN(s.orb.features, f.Integer("ORBextractor.nFeatures"));
  ATTSLAM_ASSIGN_OR_RETURN(s.orb.scale_factor, f.Number("ORBextractor.scaleFactor"));
  ATTSLAM_ASSIGN_OR_RETURN(s.orb.levels, f.Integer("ORBextractor.nLevels"));
  ATTSLAM_ASSIGN_OR_RETURN(s.orb.ini_fast, f.Integer("ORBextractor.iniThFAST"));
  ATTSLAM_ASSIGN_OR_RETURN(s.orb.min_fast, f.Integer("ORBextractor.minThFAST"));

  if (f.Has("Entropy.mode")) {
    ATTSLAM_ASSIGN_OR_RETURN(const std::string mode, f.Text("Entropy.mode"));
    s.entropy.mode = ParseEntropyMode(mode);
    if (!s.entropy.mode) {
      return f.Error("Entropy.mode: expected \"off\", \"veto\", \"trigger\" or \"both\", found \"" + mode + "\"");
    }
  }
  if (f.Has("Entropy.threshold")) {
    ATTSLAM_ASSIGN_OR_RETURN(s.entropy.threshold, f.Number("Entropy.threshold"));
    EntropyKeyFrameOptions entropy;
    s.entropy.ApplyTo(&entropy);
    const Status entropy_ok = entropy.Validate();
    if (!entropy_ok.ok()) return Status(entropy_ok.code(), path + ": " + entropy_ok.message());
  }

  if (f.Has("Saliency.source")) {
    ATTSLAM_ASSIGN_OR_RETURN(s.saliency.source, f.Text("Saliency.source"));
  }
  if (f.Has("Saliency.floor")) {
    ATTSLAM_ASSIGN_OR_RETURN(const double floor, f.Number("Saliency.floor"));
    if (floor < 0.0 || floor > 255.0) {
      return f.Error("Saliency.floor: expected a number in 0..255 (b in w = (p + b) / 255), found " +
                     FormatDouble(floor));
    }
    s.saliency.floor = floor;
  }

  const Status cam_ok = cam.Validate();
  if (!cam_ok.ok()) return Status(cam_ok.code(), path + ": " + cam_ok.message());
  const Status orb_ok = s.orb.Validate();
  if (!orb_ok.ok()) return Status(orb_ok.code(), path + ": " + orb_ok.message());
  return s;
}

// OpenCV 4.x reports YAML syntax errors as "<file>(<line>): <what>", and 4.6 puts that text in e.func with the
// parser's function name in e.err. Turn it into "file:line: what".
Status FromOpenCvParseError(const cv::Exception& e, const std::string& path) {
  for (const std::string& text : {e.func, e.err}) {
    const std::string prefix = path + "(";
    if (text.rfind(prefix, 0) != 0) continue;
    const std::size_t close = text.find(')', prefix.size());
    if (close == std::string::npos) continue;
    const std::optional<long long> line =
        ParseInt64(std::string_view(text).substr(prefix.size(), close - prefix.size()));
    if (!line) continue;
    std::string_view what = std::string_view(text).substr(close + 1);
    if (!what.empty() && what.front() == ':') what.remove_prefix(1);
    return Status::ParseErrorAt(path, static_cast<long>(*line), std::string(Trim(what)) + " (OpenCV YAML parser)");
  }
  return Status::ParseError(path + ": OpenCV cannot parse the file: " + e.err + " " + e.func);
}

}  // namespace

Result<Settings> ReadOrbSlamSettings(const fs::path& path, std::optional<ImageSize> dataset_size) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Status::NotFound(path.string() + ": settings file not found");
  try {
    cv::FileStorage storage(path.string(), cv::FileStorage::READ);
    if (!storage.isOpened()) return Status::ParseError(path.string() + ": cannot open as an OpenCV YAML file");
    return ReadSettings(storage, path.string(), dataset_size);
  } catch (const cv::Exception& e) {
    return FromOpenCvParseError(e, path.string());
  } catch (const std::exception& e) {
    // OpenCV 4.6's YAML parser also lets standard exceptions out on some malformed files: "%YAML:1.\n{ :" throws
    // std::length_error from inside cv::FileStorage's constructor (found by tests/fuzz/settings_fuzzer). Still a
    // file it cannot parse, not a reason to terminate.
    return Status::ParseError(path.string() + ": OpenCV cannot parse the file: " + e.what());
  }
}

}  // namespace attslam::io
