// RunChild on /bin/sh: exit codes, a killing signal, the output files, arguments that a shell would split, a
// program that does not exist, a child started with SIGINT's default action while its parent blocks it; FileTail.
#include "runtime/apps/child_process.h"

#include <gtest/gtest.h>

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

class ChildProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("attslam_child_process_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  ChildCommand Shell(const std::string& script, std::vector<std::string> extra = {}) const {
    ChildCommand c;
    c.executable = "/bin/sh";
    c.args = {"-c", script, "sh"};
    c.args.insert(c.args.end(), extra.begin(), extra.end());
    c.stdout_file = dir_ / "out.txt";
    c.stderr_file = dir_ / "err.txt";
    return c;
  }
  static std::string Read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

TEST_F(ChildProcess, ExitCodeAndOutputFiles) {
  Result<ChildExit> r = RunChild(Shell("echo to-out; echo e1 >&2; echo e2 >&2; exit 3"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->exit_code, 3);
  EXPECT_EQ(r->signal, 0);
  EXPECT_FALSE(r->ok());
  EXPECT_GE(r->wall_s, 0.0);
  EXPECT_EQ(Read(dir_ / "out.txt"), "to-out\n");
  EXPECT_EQ(Read(dir_ / "err.txt"), "e1\ne2\n");
  Result<ChildExit> zero = RunChild(Shell("exit 0"));
  ASSERT_TRUE(zero.ok());
  EXPECT_TRUE(zero->ok());
  EXPECT_EQ(Read(dir_ / "out.txt"), "");  // truncated, not appended to
}

TEST_F(ChildProcess, ArgumentsReachTheChildUnsplit) {
  // "$#" and "$1" of the script: one argument with a space, a quote and a semicolon stays one.
  Result<ChildExit> r = RunChild(Shell("printf '%s|%s' \"$#\" \"$1\"", {"a b'c; exit 9"}));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->exit_code, 0);
  EXPECT_EQ(Read(dir_ / "out.txt"), "1|a b'c; exit 9");
}

TEST_F(ChildProcess, ASignalIsReportedAs128PlusItsNumber) {
  Result<ChildExit> r = RunChild(Shell("kill -TERM $$; sleep 5"));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->signal, SIGTERM);
  EXPECT_EQ(r->exit_code, 128 + SIGTERM);
}

TEST_F(ChildProcess, TheChildGetsDefaultSigintWhileTheParentBlocksIt) {
  sigset_t block, previous;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  ASSERT_EQ(pthread_sigmask(SIG_BLOCK, &block, &previous), 0);
  // With the parent's mask inherited, the child's SIGINT would stay pending and it would exit 0.
  Result<ChildExit> r = RunChild(Shell("kill -INT $$; exit 0"));
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->signal, SIGINT);
  EXPECT_EQ(r->exit_code, 130);
}

TEST_F(ChildProcess, AProgramThatIsNotThereIsAnError) {
  ChildCommand c = Shell("exit 0");
  c.executable = dir_ / "no_such_program";
  Result<ChildExit> r = RunChild(c);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no_such_program"), std::string::npos) << r.status().message();
  c = Shell("exit 0");
  c.stderr_file = dir_ / "missing_folder" / "err.txt";
  EXPECT_FALSE(RunChild(c).ok());
}

TEST_F(ChildProcess, FileTailKeepsTheLastLines) {
  const fs::path p = dir_ / "tail.txt";
  std::ofstream(p) << "one\ntwo\nthree\nfour\n\n";
  EXPECT_EQ(FileTail(p, 2), "three\nfour");  // trailing blank lines dropped first
  EXPECT_EQ(FileTail(p, 10), "one\ntwo\nthree\nfour");
  EXPECT_EQ(FileTail(p, 1), "four");
  EXPECT_EQ(FileTail(p, 0), "");
  EXPECT_EQ(FileTail(p, 10, 9), "ee\nfour");  // the last 9 bytes are "ee\nfour\n\n"
  EXPECT_EQ(FileTail(dir_ / "absent.txt"), "");
}

}  // namespace
}  // namespace attslam::cli
