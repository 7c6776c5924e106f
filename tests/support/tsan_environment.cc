// Linked into every test under the tsan preset only (tests/CMakeLists.txt).
//
// Debian's TBB and OpenCV are not built with -fsanitize=thread, so TSan cannot see the happens-before edges of
// their task hand-offs and reports every tbb::parallel_for / cv::parallel_for_ body as a race. The pipeline's own
// threads (tracking, mapping, the snapshot mailbox) are what the tsan preset checks, so the libraries' pools are
// reduced to the calling thread: their work still runs, on the thread that asked for it.
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>
#include <opencv2/core/utility.hpp>

#include <memory>

namespace {

class SingleThreadedLibraries : public ::testing::Environment {
 public:
  void SetUp() override {
    control_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, 1);
    cv::setNumThreads(0);
  }
  void TearDown() override { control_.reset(); }

 private:
  std::unique_ptr<tbb::global_control> control_;
};

[[maybe_unused]] ::testing::Environment* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new SingleThreadedLibraries);

}  // namespace
