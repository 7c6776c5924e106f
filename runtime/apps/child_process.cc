#include "runtime/apps/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

extern char** environ;  // POSIX: the parent's environment, passed on to the child unchanged

namespace attslam::cli {

namespace {

// The posix_spawn attribute and file-action objects, destroyed however RunChild returns.
class SpawnSetup {
 public:
  SpawnSetup() {
    posix_spawnattr_init(&attr_);
    posix_spawn_file_actions_init(&actions_);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions_);
    posix_spawnattr_destroy(&attr_);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;

  posix_spawnattr_t attr_;
  posix_spawn_file_actions_t actions_;
};

}  // namespace

Result<ChildExit> RunChild(const ChildCommand& command) {
  SpawnSetup setup;
  // An empty mask and default SIGINT/SIGTERM in the child (see the header).
  sigset_t empty, defaults;
  sigemptyset(&empty);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigmask(&setup.attr_, &empty);
  posix_spawnattr_setsigdefault(&setup.attr_, &defaults);
  posix_spawnattr_setflags(&setup.attr_, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  const std::string out = command.stdout_file.string(), err = command.stderr_file.string();
  constexpr int kFlags = O_WRONLY | O_CREAT | O_TRUNC;  // not O_CLOEXEC: these are the fds the program gets
  posix_spawn_file_actions_addopen(&setup.actions_, STDOUT_FILENO, out.c_str(), kFlags, 0644);
  posix_spawn_file_actions_addopen(&setup.actions_, STDERR_FILENO, err.c_str(), kFlags, 0644);

  const std::string exe = command.executable.string();
  std::vector<std::string> words;
  words.reserve(command.args.size() + 1);
  words.push_back(exe);
  words.insert(words.end(), command.args.begin(), command.args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);

  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  // glibc reports a failed exec or a failed file action as posix_spawn's return value.
  const int spawn_error = posix_spawn(&pid, exe.c_str(), &setup.actions_, &setup.attr_, argv.data(), environ);
  if (spawn_error != 0) {
    return Status::IoError("cannot start " + exe + " (stdout " + out + ", stderr " + err +
                           "): " + std::strerror(spawn_error));
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return Status::Internal("waitpid(" + std::to_string(pid) + "): " + std::strerror(errno));
  }
  ChildExit exit;
  exit.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFSIGNALED(status)) {
    exit.signal = WTERMSIG(status);
    exit.exit_code = 128 + exit.signal;
  } else {
    exit.exit_code = WEXITSTATUS(status);
  }
  return exit;
}

std::string FileTail(const std::filesystem::path& path, std::size_t max_lines, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::stringstream content;
  content << in.rdbuf();
  std::string text = content.str();
  if (text.size() > max_bytes) text.erase(0, text.size() - max_bytes);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  // Keep the text after the max_lines-th newline from the end.
  std::size_t begin = text.size(), lines = 0;
  while (begin > 0 && lines < max_lines) {
    --begin;
    if (text[begin] == '\n' && ++lines == max_lines) {
      ++begin;
      break;
    }
  }
  return text.substr(begin);
}

}  // namespace attslam::cli
