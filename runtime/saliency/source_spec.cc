#include "runtime/saliency/source_spec.h"

#include <system_error>

#include "runtime/saliency/map_directory.h"

namespace attslam::saliency {

Result<SaliencySpec> SaliencySpec::Parse(std::string_view text) {
  SaliencySpec spec;
  if (text == "none") {
    spec.kind = SaliencyKind::kNone;
  } else if (text == "salnavnet") {
    spec.kind = SaliencyKind::kSalNavNet;
  } else if (text == "salnavnet-f32") {
    spec.kind = SaliencyKind::kSalNavNetF32;
  } else if (text == "centre" || text == "center") {
    spec.kind = SaliencyKind::kCentre;
  } else if (text == "spectral") {
    spec.kind = SaliencyKind::kSpectral;
  } else if (text.starts_with("maps:") && text.size() > 5) {
    spec.kind = SaliencyKind::kMaps;
    spec.maps_dir = std::filesystem::path(std::string(text.substr(5)));
  } else {
    return Status::InvalidArgument("saliency source '" + std::string(text) +
                                   "': expected none, salnavnet, salnavnet-f32, centre, spectral or maps:DIR");
  }
  return spec;
}

std::string SaliencySpec::ToString() const {
  switch (kind) {
    case SaliencyKind::kNone: return "none";
    case SaliencyKind::kSalNavNet: return "salnavnet";
    case SaliencyKind::kSalNavNetF32: return "salnavnet-f32";
    case SaliencyKind::kCentre: return "centre";
    case SaliencyKind::kSpectral: return "spectral";
    case SaliencyKind::kMaps: return "maps:" + maps_dir.string();
  }
  return "unknown";
}

Result<std::unique_ptr<SaliencySource>> MakeSaliencySource(const SaliencySpec& spec,
                                                           const std::filesystem::path& model_dir, kernels::Isa isa) {
  switch (spec.kind) {
    case SaliencyKind::kNone: return std::unique_ptr<SaliencySource>();
    case SaliencyKind::kSalNavNet:
    case SaliencyKind::kSalNavNetF32: {
      const std::filesystem::path file =
          model_dir / (spec.kind == SaliencyKind::kSalNavNet ? kLiteInt8ModelFile : kLiteF32ModelFile);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(file, ec)) {
        return Status::NotFound("saliency source " + spec.ToString() + ": model file " + file.string() +
                                " does not exist");
      }
      ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<SalNavNetSaliency> net, SalNavNetSaliency::Load(file.string(), isa));
      return std::unique_ptr<SaliencySource>(std::move(net));
    }
    case SaliencyKind::kCentre: return std::unique_ptr<SaliencySource>(std::make_unique<CenterBiasSaliency>());
    case SaliencyKind::kSpectral:
      return std::unique_ptr<SaliencySource>(std::make_unique<SpectralResidualSaliency>());
    case SaliencyKind::kMaps: {
      ATTSLAM_ASSIGN_OR_RETURN(std::unique_ptr<MapDirectorySaliency> maps, MapDirectorySaliency::Open(spec.maps_dir));
      return std::unique_ptr<SaliencySource>(std::move(maps));
    }
  }
  return Status::Internal("saliency source: unhandled kind");
}

}  // namespace attslam::saliency
