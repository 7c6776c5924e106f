// libFuzzer harness of EuRoC's cam0/data.csv reader (runtime/io/euroc.h: ReadEurocImageList). The image folder
// is a scratch folder holding a few empty "images" whose names the corpus uses (the reader only checks that a
// listed file exists), so inputs get past the existence check and on to the next row. A successful read promises
// strictly increasing stamps and an existing regular file per frame.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "runtime/io/euroc.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// The scratch folder: data.csv beside data/ with the images of the seed corpus.
const attslam::fuzz::ScratchDir& Scratch() {
  static const attslam::fuzz::ScratchDir scratch("euroc_image_list");
  static const bool images_made = [] {
    const auto inside = scratch.Enter();
    std::filesystem::create_directories(scratch.dir() / "data");
    for (const char* name :
         {"1403715273262142976.png", "1403715273312143104.png", "1403715273362142976.png", "a.png", "0.png", "1.png"}) {
      scratch.Write(std::string("data/") + name, "");
    }
    return true;
  }();
  (void)images_made;
  return scratch;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const attslam::fuzz::ScratchDir& scratch = Scratch();
  const auto inside = scratch.Enter();
  const auto csv = scratch.Write("data.csv", attslam::fuzz::AsText(data, size));
  const attslam::Result<std::vector<attslam::io::ImageFrame>> frames =
      attslam::io::ReadEurocImageList(csv, scratch.dir() / "data");
  if (!frames.ok()) return 0;
  for (std::size_t i = 0; i < frames->size(); ++i) {
    const attslam::io::ImageFrame& f = (*frames)[i];
    ATTSLAM_FUZZ_CHECK(i == 0 || f.t_ns > (*frames)[i - 1].t_ns, "stamps not strictly increasing");
    std::error_code ec;
    ATTSLAM_FUZZ_CHECK(std::filesystem::is_regular_file(f.path, ec), f.path.string() + " is not a file");
  }
  return 0;
}
