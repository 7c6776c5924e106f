#include "runtime/core/trace.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace attslam::trace {

Track::Track(std::string name, int tid, std::size_t capacity)
    : name_(std::move(name)), tid_(tid), ring_(std::max<std::size_t>(capacity, 1)) {}

void Track::Slice(const char* name, SteadyClock::time_point begin, SteadyClock::time_point end, std::int64_t frame,
                  std::initializer_list<Arg> args) {
  Event& e = Next();
  e.name = name;
  e.kind = Event::Kind::kSlice;
  e.begin = begin;
  e.duration = end - begin;
  e.frame = frame;
  std::size_t i = 0;
  for (const Arg& a : args) {
    if (i == e.args.size()) break;
    e.args[i++] = a;
  }
  for (; i < e.args.size(); ++i) e.args[i] = Arg{};
}

void Track::Counter(const char* name, double value, SteadyClock::time_point at) {
  Event& e = Next();
  e.name = name;
  e.kind = Event::Kind::kCounter;
  e.begin = at;
  e.duration = {};
  e.frame = -1;
  e.args.fill(Arg{});
  e.args[0] = {name, value};
}

Recorder::Recorder(std::size_t capacity_per_track) : epoch_(SteadyClock::now()), capacity_(capacity_per_track) {}

Track* Recorder::AddTrack(std::string thread_name) {
  tracks_.push_back(std::make_unique<Track>(std::move(thread_name), static_cast<int>(tracks_.size()) + 1, capacity_));
  return tracks_.back().get();
}

namespace {

// Names are literals of ours and thread names are ours too; escape the two characters JSON cannot take raw anyway.
void AppendQuoted(std::string* out, const char* text) {
  out->push_back('"');
  for (const char* c = text; *c != '\0'; ++c) {
    if (*c == '"' || *c == '\\') out->push_back('\\');
    out->push_back(*c);
  }
  out->push_back('"');
}

void AppendNumber(std::string* out, double v) {
  if (!std::isfinite(v)) {  // JSON has no NaN or infinity
    out->append("null");
    return;
  }
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  out->append(buf);
}

}  // namespace

std::string Recorder::Json() const {
  std::string out;
  std::size_t events = 0;
  for (const auto& t : tracks_) events += t->recorded() - t->overwritten();
  out.reserve(160 * events + 1024);
  out += "{\"displayTimeUnit\":\"ms\",\"traceEvents\":[\n";
  bool first = true;
  const auto separator = [&] {
    if (!first) out += ",\n";
    first = false;
  };
  const auto micros = [&](SteadyClock::time_point t) {
    return std::chrono::duration<double, std::micro>(t - epoch_).count();
  };
  char buf[160];
  for (const auto& t : tracks_) {
    separator();
    std::snprintf(buf, sizeof(buf),
                  "{\"ph\":\"M\",\"pid\":1,\"tid\":%d,\"name\":\"thread_name\",\"args\":{\"name\":", t->tid());
    out += buf;
    AppendQuoted(&out, t->name().c_str());
    out += "}}";
    t->ForEach([&](const Event& e) {
      separator();
      out += "{\"name\":";
      AppendQuoted(&out, e.name);
      if (e.kind == Event::Kind::kSlice) {
        std::snprintf(buf, sizeof(buf), ",\"ph\":\"X\",\"pid\":1,\"tid\":%d,\"ts\":%.3f,\"dur\":%.3f", t->tid(),
                      micros(e.begin), std::chrono::duration<double, std::micro>(e.duration).count());
      } else {
        std::snprintf(buf, sizeof(buf), ",\"ph\":\"C\",\"pid\":1,\"tid\":%d,\"ts\":%.3f", t->tid(), micros(e.begin));
      }
      out += buf;
      out += ",\"args\":{";
      bool first_arg = true;
      if (e.kind == Event::Kind::kSlice && e.frame >= 0) {
        out += "\"frame\":" + std::to_string(e.frame);
        first_arg = false;
      }
      for (const Arg& a : e.args) {
        if (a.name == nullptr) continue;
        if (!first_arg) out.push_back(',');
        first_arg = false;
        AppendQuoted(&out, a.name);
        out.push_back(':');
        AppendNumber(&out, a.value);
      }
      out += "}}";
    });
  }
  out += "\n],\"otherData\":{";
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = *tracks_[i];
    if (i > 0) out.push_back(',');
    AppendQuoted(&out, t.name().c_str());
    std::snprintf(buf, sizeof(buf), ":{\"recorded\":%llu,\"overwritten\":%llu}",
                  static_cast<unsigned long long>(t.recorded()), static_cast<unsigned long long>(t.overwritten()));
    out += buf;
  }
  out += "}}\n";
  return out;
}

}  // namespace attslam::trace
