#include "runtime/core/trace.h"

#include <algorithm>
#include <utility>

#include <nlohmann/json.hpp>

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

std::string Recorder::Json() const {
  const auto micros = [&](SteadyClock::time_point t) {
    return std::chrono::duration<double, std::micro>(t - epoch_).count();
  };
  nlohmann::json events = nlohmann::json::array();
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& t : tracks_) {
    events.push_back(
        {{"ph", "M"}, {"pid", 1}, {"tid", t->tid()}, {"name", "thread_name"}, {"args", {{"name", t->name()}}}});
    t->ForEach([&](const Event& e) {
      nlohmann::json args = nlohmann::json::object();
      if (e.kind == Event::Kind::kSlice && e.frame >= 0) args["frame"] = e.frame;
      for (const Arg& a : e.args) {
        if (a.name != nullptr) args[a.name] = a.value;  // nlohmann writes NaN as null: JSON has no NaN
      }
      nlohmann::json event = {{"name", e.name}, {"pid", 1}, {"tid", t->tid()}, {"ts", micros(e.begin)}};
      if (e.kind == Event::Kind::kSlice) {
        event["ph"] = "X";
        event["dur"] = std::chrono::duration<double, std::micro>(e.duration).count();
      } else {
        event["ph"] = "C";
      }
      event["args"] = std::move(args);
      events.push_back(std::move(event));
    });
    counts[t->name()] = {{"recorded", t->recorded()}, {"overwritten", t->overwritten()}};
  }
  const nlohmann::json trace = {{"displayTimeUnit", "ms"}, {"traceEvents", std::move(events)}, {"otherData", counts}};
  return trace.dump() + "\n";
}

}  // namespace attslam::trace
