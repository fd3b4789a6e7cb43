#pragma once
// Runs the `aspect` binary as a user would and captures what it says. Header only: the CLI test
// program defines ASPECT_CLI_PATH.

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace aspect::test {

struct CliRun {
  int status = -1;  // the exit status, -1 if it did not exit normally
  std::string out, err;
};

// Runs `aspect ARGS` through the shell; stderr goes through `errFile`, which is removed after.
// Give concurrent runs different files.
inline CliRun runCli(const std::string& args, const std::filesystem::path& errFile) {
  const std::string command = std::string(ASPECT_CLI_PATH) + " " + args + " 2>" + errFile.string();
  CliRun r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.out.append(buffer.data(), n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(errFile, std::ios::binary);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  in.close();
  std::filesystem::remove(errFile);
  return r;
}

// A stderr file for this process's runs with `tag`.
inline std::filesystem::path cliErrFile(const std::string& tag) {
  return std::filesystem::temp_directory_path() /
         ("aspect_cli_" + tag + "_" + std::to_string(::getpid()) + ".stderr");
}

}  // namespace aspect::test
