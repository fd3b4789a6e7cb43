#include "aspect/util/log.h"

#include <cstdio>
#include <mutex>
#include <string>

namespace aspect {
namespace {

std::mutex& sinkMutex() {
  static std::mutex mutex;
  return mutex;
}

LogSink& sink() {
  static LogSink current = [](LogLevel level, std::string_view message) {
    if (level == LogLevel::Info) return;
    std::fprintf(stderr, "aspect: %s: %.*s\n", level == LogLevel::Error ? "error" : "warning",
                 static_cast<int>(message.size()), message.data());
  };
  return current;
}

}  // namespace

void setLogSink(LogSink newSink) {
  std::lock_guard lock(sinkMutex());
  sink() = std::move(newSink);
}

void log(LogLevel level, std::string_view message) {
  std::lock_guard lock(sinkMutex());
  if (sink()) sink()(level, message);
}

}  // namespace aspect
