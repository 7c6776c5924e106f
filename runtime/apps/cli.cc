#include "runtime/apps/cli.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <sstream>

namespace attslam::cli {
namespace {

const OptionSpec* FindOption(const CommandSpec& spec, std::string_view name) {
  for (const OptionSpec& o : spec.options) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

long long NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Result<ArgList> ArgList::Parse(const CommandSpec& spec, const std::vector<std::string>& argv) {
  ArgList args;
  args.spec_ = &spec;
  bool only_positionals = false;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (only_positionals || a.size() < 2 || a[0] != '-' || a == "-") {
      args.positionals_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positionals = true;
      continue;
    }
    if (a == "-h" || a == "--help") {
      args.help_ = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) {
      return Status::InvalidArgument("unknown option '" + a + "' (options are spelled --name; see --help)");
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* opt = FindOption(spec, name);
    if (opt == nullptr) return Status::InvalidArgument("unknown option '--" + name + "' (see --help)");
    if (opt->value_name.empty()) {
      if (inline_value) return Status::InvalidArgument("option '--" + name + "' takes no value");
      args.values_[name] = "1";
      continue;
    }
    if (inline_value) {
      args.values_[name] = *inline_value;
    } else if (i + 1 < argv.size()) {
      args.values_[name] = argv[++i];
    } else {
      return Status::InvalidArgument("option '--" + name + "' needs a value " + opt->value_name);
    }
  }
  if (args.help_) return args;
  const int n = static_cast<int>(args.positionals_.size());
  if (n < spec.min_positionals || n > spec.max_positionals) {
    std::string expected = spec.min_positionals == spec.max_positionals
                               ? std::to_string(spec.min_positionals)
                               : std::to_string(spec.min_positionals) + " to " + std::to_string(spec.max_positionals);
    std::string message = "expected " + expected + " positional argument(s), got " + std::to_string(n);
    if (n > spec.max_positionals) message += " (first unexpected: '" + args.positionals_[spec.max_positionals] + "')";
    return Status::InvalidArgument(message + "; usage: " + spec.usage);
  }
  return args;
}

bool ArgList::Has(std::string_view name) const { return values_.find(name) != values_.end(); }

std::optional<std::string> ArgList::Get(std::string_view name) const {
  if (auto it = values_.find(name); it != values_.end()) return it->second;
  if (spec_ != nullptr) {
    if (const OptionSpec* o = FindOption(*spec_, name); o != nullptr && !o->default_value.empty()) {
      return o->default_value;
    }
  }
  return std::nullopt;
}

std::string ArgList::GetOr(std::string_view name, std::string_view fallback) const {
  std::optional<std::string> v = Get(name);
  return v ? *v : std::string(fallback);
}

Result<double> ArgList::GetDouble(std::string_view name, double fallback) const {
  std::optional<std::string> v = Get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (v->empty() || end != v->c_str() + v->size()) {
    return Status::InvalidArgument("--" + std::string(name) + ": expected a number, got '" + *v + "'");
  }
  return d;
}

Result<long long> ArgList::GetInt(std::string_view name, long long fallback) const {
  std::optional<std::string> v = Get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const long long x = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || end != v->c_str() + v->size()) {
    return Status::InvalidArgument("--" + std::string(name) + ": expected an integer, got '" + *v + "'");
  }
  return x;
}

std::string FormatHelp(const CommandSpec& spec) {
  std::ostringstream os;
  os << "usage: " << spec.usage << "\n\n" << spec.summary << "\n";
  if (!spec.description.empty()) os << "\n" << spec.description << "\n";
  os << "\noptions:\n";
  std::size_t width = 10;
  for (const OptionSpec& o : spec.options) {
    width = std::max(width, o.name.size() + (o.value_name.empty() ? 0 : o.value_name.size() + 1));
  }
  auto line = [&](const std::string& left, const std::string& help) {
    os << "  --" << left << std::string(width + 2 - left.size(), ' ') << help << "\n";
  };
  for (const OptionSpec& o : spec.options) {
    std::string left = o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    std::string help = o.help;
    if (!o.default_value.empty()) help += " (default " + o.default_value + ")";
    line(left, help);
  }
  line("help", "print this help");
  return os.str();
}

void PrintError(std::string_view command, const Status& status) {
  std::fprintf(stderr, "attslam %.*s: %s\n", static_cast<int>(command.size()), command.data(),
               status.ToString().c_str());
}

ProgressBar::ProgressBar(std::string label, long long total)
    : label_(std::move(label)), total_(total), tty_(isatty(STDERR_FILENO) != 0) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && tty_) std::fputc('\n', stderr);
}

void ProgressBar::Update(long long done) {
  if (!tty_ || finished_) return;
  const long long now = NowNs();
  if (now - last_draw_ns_ < 100'000'000 && done < total_) return;
  last_draw_ns_ = now;
  Draw(done, false);
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  if (tty_) {
    Draw(total_, true);
    std::fputc('\n', stderr);
  }
}

void ProgressBar::Draw(long long done, bool final_draw) {
  constexpr int kWidth = 30;
  const double frac = total_ > 0 ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total_)) : 1.0;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), '.');
  std::fprintf(stderr, "\r%s [%s] %lld/%lld%s", label_.c_str(), bar.c_str(), done, total_, final_draw ? "" : " ");
  std::fflush(stderr);
}

}  // namespace attslam::cli
