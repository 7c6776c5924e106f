// Shared by the libFuzzer harnesses of tests/fuzz: a scratch folder for readers that take a path, and a check that
// turns a broken reader promise into a crash libFuzzer records.
//
// The readers of runtime/io take paths (TextFile::Read, cv::FileStorage, yaml-cpp through TextFile), so each
// input is written to a file of a per-process folder on /dev/shm (tmpfs: no disk I/O) and read back from there;
// that costs a few microseconds per input, well below the parse itself.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace attslam::fuzz {

// A reader promised something about a successful result and broke it: abort with the reason, so libFuzzer saves
// the input as a crash (a plain `return` would hide it).
#define ATTSLAM_FUZZ_CHECK(cond, what)                                                       \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s (%s)\n", __FILE__, __LINE__, #cond, \
                   std::string(what).c_str());                                               \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)

// "/dev/shm/attslam-fuzz-<harness>-<pid>/", created on construction and removed with everything in it on
// destruction (libFuzzer returns from main after -max_total_time / -runs, so static destructors run; after a crash
// the folder stays behind, a few bytes on tmpfs). Falls back to the system temp folder without /dev/shm.
// Each input is handled inside it (Enter(): chdir there for the call, and back), with relative names
// ("settings.yaml", "data/..."), so the paths the readers see, copy into messages and compare are the same in every
// process. With the pid in them, the comparisons libFuzzer traces (and feeds back into mutations) differ from run to
// run, and `run.sh --ci` would not try the same inputs on every machine. Between calls the working directory is
// libFuzzer's again, so its relative corpus and artifact paths keep working.
class ScratchDir {
 public:
  explicit ScratchDir(std::string_view harness) {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    dir_ = base / ("attslam-fuzz-" + std::string(harness) + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  // The working directory is the scratch folder while this lives.
  class Inside {
   public:
    explicit Inside(const std::filesystem::path& dir) : previous_(::open(".", O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
      ATTSLAM_FUZZ_CHECK(previous_ >= 0 && ::chdir(dir.c_str()) == 0,
                         "cannot enter the scratch folder " + dir.string());
    }
    ~Inside() {
      if (::fchdir(previous_) != 0) std::abort();
      ::close(previous_);
    }
    Inside(const Inside&) = delete;
    Inside& operator=(const Inside&) = delete;

   private:
    int previous_;
  };
  [[nodiscard]] Inside Enter() const { return Inside(dir_); }

  // The folder as the readers see it inside Enter(): the working directory.
  std::filesystem::path dir() const { return "."; }

  // Writes `bytes` to <dir>/<name> (replacing it) and returns its relative path, `name`; call inside Enter().
  std::filesystem::path Write(std::string_view name, std::string_view bytes) const {
    const std::filesystem::path path = std::string(name);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    ATTSLAM_FUZZ_CHECK(static_cast<bool>(out), "cannot write the scratch file " + path.string());
    return path;
  }

 private:
  std::filesystem::path dir_;
};

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace attslam::fuzz
