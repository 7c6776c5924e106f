#include "runtime/apps/cli.h"

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <memory>

namespace attslam::cli {
namespace {

long long NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The help of one subcommand: "usage: ...", the summary, the description, then CLI11's option list with each
// option's value name and "(default X)" after its description, as the hand-written help had it.
class HelpFormatter final : public CLI::Formatter {
 public:
  explicit HelpFormatter(CommandText text) : text_(std::move(text)) {}

  std::string make_help(const CLI::App* app, std::string, CLI::AppFormatMode mode) const override {
    std::string out = "usage: " + text_.usage + "\n\n" + text_.summary + "\n";
    if (!text_.description.empty()) out += "\n" + text_.description + "\n";
    return out + make_positionals(app) + make_groups(app, mode) + "\n";
  }
  std::string make_option_opts(const CLI::Option* opt) const override {
    // A flag takes no value; a positional is named by itself.
    return opt->get_type_size() == 0 || opt->get_type_name().empty() ? std::string() : " " + opt->get_type_name();
  }
  std::string make_option_desc(const CLI::Option* opt) const override {
    const std::string& d = opt->get_default_str();
    return opt->get_description() + (d.empty() ? "" : " (default " + d + ")");
  }

 private:
  CommandText text_;
};

}  // namespace

void SetUpCommand(CLI::App& app, const CommandText& text) {
  app.name("attslam " + text.name);
  app.option_defaults()->group("options")->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.set_help_flag("-h,--help", "print this help");
  app.formatter(std::make_shared<HelpFormatter>(text));
  app.get_formatter()->column_width(28);
  app.get_formatter()->label("Positionals", "arguments");
}

std::optional<int> ParseCommandLine(CLI::App& app, const CommandText& text, const std::vector<std::string>& argv) {
  try {
    app.parse(std::vector<std::string>(argv.rbegin(), argv.rend()));  // CLI11 takes the words last first
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    PrintError(text.name, Status::InvalidArgument(std::string(e.what()) + " (see attslam " + text.name + " --help)"));
    return kExitUsage;
  }
  return std::nullopt;
}

CLI::Validator ExpectNumber() {
  return CLI::Validator(
      [](std::string& value) {
        std::string copy = value;
        return CLI::Number(copy).empty() ? std::string() : "expected a number, got '" + value + "'";
      },
      "");
}

CLI::Validator ExpectInteger() {
  return CLI::Validator(
      [](std::string& value) {
        // Decimal digits without a leading zero, so that CLI11's base-detecting conversion reads them as decimal;
        // from_chars rejects what overflows 64 bits (CLI11's conversion would clamp it to the largest value).
        std::string_view digits = value;
        const bool plus = !digits.empty() && digits.front() == '+';
        if (plus) digits.remove_prefix(1);
        const std::string_view magnitude =
            !plus && !digits.empty() && digits.front() == '-' ? digits.substr(1) : digits;
        long long parsed = 0;
        const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), parsed);
        const bool decimal = !magnitude.empty() && magnitude.front() >= '0' && magnitude.front() <= '9' &&
                             (magnitude.size() == 1 || magnitude.front() != '0') && error == std::errc() &&
                             end == digits.data() + digits.size();
        return decimal ? std::string() : "expected an integer, got '" + value + "'";
      },
      "");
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

void ProgressBar::Interrupt() {
  if (!tty_ || finished_) return;
  std::fputs("\r\033[K", stderr);  // carriage return, erase to the end of the line
  last_draw_ns_ = 0;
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
