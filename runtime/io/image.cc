#include "runtime/io/image.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "runtime/io/text_file.h"

namespace attslam::io {
namespace {

constexpr std::array<std::uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// CRC-32 (ISO 3309, polynomial 0xEDB88320 reflected) as PNG uses it, table built at compile time.
constexpr std::array<std::uint32_t, 256> MakeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = MakeCrcTable();

std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = kCrcTable[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t BigEndian32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

bool IsPng(const std::vector<std::uint8_t>& b) {
  return b.size() >= kPngSignature.size() && std::equal(kPngSignature.begin(), kPngSignature.end(), b.begin());
}
bool IsJpeg(const std::vector<std::uint8_t>& b) {
  return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}

Result<std::vector<std::uint8_t>> ReadBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return Status::NotFound(path.string() + ": image file not found");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return Status::IoError(path.string() + ": cannot get the file size: " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::IoError(path.string() + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (in.gcount() != static_cast<std::streamsize>(bytes.size()))
    return Status::IoError(path.string() + ": read failed");
  if (bytes.empty()) return Status::ParseError(path.string() + ": empty image file (0 bytes)");
  return bytes;
}

std::string SizeText(ImageSize s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

}  // namespace

Status VerifyPng(const std::vector<std::uint8_t>& bytes, const std::string& path) {
  if (!IsPng(bytes)) return Status::ParseError(path + ": not a PNG file (bad signature)");
  std::size_t pos = kPngSignature.size();
  bool first = true;
  while (true) {
    if (pos + 12 > bytes.size()) {
      return Status::ParseError(path + ": truncated PNG: file ends at byte " + std::to_string(bytes.size()) +
                                " inside a chunk header, before the IEND chunk");
    }
    const std::uint32_t length = BigEndian32(&bytes[pos]);
    const std::string type(reinterpret_cast<const char*>(&bytes[pos + 4]), 4);
    if (length > 0x7FFFFFFFu)
      return Status::ParseError(path + ": corrupt PNG: chunk length over 2^31 at byte " + std::to_string(pos));
    if (first && type != "IHDR")
      return Status::ParseError(path + ": corrupt PNG: first chunk is '" + type + "', expected IHDR");
    first = false;
    const std::size_t end = pos + 12 + length;  // length + type + data + crc
    if (end > bytes.size()) {
      return Status::ParseError(path + ": truncated PNG: chunk '" + type + "' at byte " + std::to_string(pos) +
                                " needs " + std::to_string(end) + " bytes, the file has " +
                                std::to_string(bytes.size()) + " (no IEND chunk)");
    }
    const std::uint32_t stored = BigEndian32(&bytes[pos + 8 + length]);
    if (Crc32(&bytes[pos + 4], length + 4) != stored) {
      return Status::ParseError(path + ": corrupt PNG: CRC mismatch in chunk '" + type + "' at byte " +
                                std::to_string(pos));
    }
    pos = end;
    if (type == "IEND") break;
  }
  if (pos != bytes.size()) {
    return Status::ParseError(path + ": corrupt PNG: " + std::to_string(bytes.size() - pos) +
                              " bytes after the IEND chunk");
  }
  return Status::Ok();
}

Status VerifyJpeg(const std::vector<std::uint8_t>& bytes, const std::string& path) {
  if (!IsJpeg(bytes)) return Status::ParseError(path + ": not a JPEG file (no SOI marker)");
  // Some writers pad after EOI; accept zero bytes of padding after it, nothing else.
  std::size_t end = bytes.size();
  while (end > 2 && bytes[end - 1] == 0x00) --end;
  if (end < 4 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9) {
    return Status::ParseError(path + ": truncated JPEG: the file does not end with the EOI marker (FF D9)");
  }
  return Status::Ok();
}

Result<cv::Mat> LoadGrayImage(const std::filesystem::path& path, ImageSize expected, std::string_view size_source) {
  ATTSLAM_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, ReadBytes(path));
  const std::string name = path.string();
  if (IsPng(bytes)) {
    ATTSLAM_RETURN_IF_ERROR(VerifyPng(bytes, name));
  } else if (IsJpeg(bytes)) {
    ATTSLAM_RETURN_IF_ERROR(VerifyJpeg(bytes, name));
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return Status::ParseError(name + ": cannot decode image: " + e.what());
  }
  if (image.empty()) return Status::ParseError(name + ": cannot decode image (unknown format or corrupt data)");
  if (image.type() != CV_8UC1) return Status::Unsupported(name + ": decoded image is not 8-bit grey");
  const ImageSize actual{image.cols, image.rows};
  if (expected.width > 0 && expected.height > 0 && !(actual == expected)) {
    return Status::InvalidArgument(name + ": image is " + SizeText(actual) + " pixels, expected " + SizeText(expected) +
                                   " from " + std::string(size_source));
  }
  return image;
}

Result<ImageSize> ReadImageSize(const std::filesystem::path& path) {
  ATTSLAM_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, ReadBytes(path));
  // IHDR is the first chunk: signature (8), length (4), "IHDR" (4), width (4), height (4).
  if (IsPng(bytes) && bytes.size() >= 24 && std::memcmp(&bytes[12], "IHDR", 4) == 0) {
    return ImageSize{static_cast<int>(BigEndian32(&bytes[16])), static_cast<int>(BigEndian32(&bytes[20]))};
  }
  ATTSLAM_ASSIGN_OR_RETURN(cv::Mat image, LoadGrayImage(path));
  return ImageSize{image.cols, image.rows};
}

Status WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.empty()) return Status::InvalidArgument(path.string() + ": cannot write an empty image");
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(".png", image, bytes)) return Status::IoError(path.string() + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return Status::IoError(path.string() + ": PNG encoding failed: " + e.what());
  }
  return WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace attslam::io
