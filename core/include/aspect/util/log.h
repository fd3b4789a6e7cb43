#pragma once
// One sink for library diagnostics (Embree and OpenSubdiv error callbacks feed it). The library
// never prints on its own: the CLI and the editor decide where messages go.

#include <functional>
#include <string_view>

namespace aspect {

enum class LogLevel { Info, Warning, Error };

using LogSink = std::function<void(LogLevel, std::string_view)>;

// Replaces the process-wide sink (default: warnings and errors to stderr). Thread-safe.
void setLogSink(LogSink sink);
void log(LogLevel level, std::string_view message);

}  // namespace aspect
