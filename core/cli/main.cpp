// aspect: the command-line face of every capability. Exit status 0 on success, 2 on bad input
// with one line on stderr naming the file and the problem.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "aspect/util/log.h"
#include "cli_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Aspect: view-dependent textures on smooth manifold surfaces", "aspect"};
  app.set_version_flag("--version", std::string("aspect ") + ASPECT_VERSION);
  app.require_subcommand(1);
  aspect::cli::addInfoCommand(app);
  aspect::cli::addChartsCommand(app);
  aspect::cli::addProjectCommands(app);
  aspect::cli::addExportCommand(app);
  aspect::cli::addEditCommands(app);
  aspect::cli::addBenchCommand(app);
  aspect::cli::addEvalCommand(app);
  aspect::cli::addSynthCommand(app);
  aspect::cli::addRepairCommand(app);
  // CLI11 would answer a misspelt command with "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->check_name(word);
    }
    if (!known) {
      std::fprintf(stderr,
                   "aspect: unknown command \"%s\" (the commands are %s; see aspect --help)\n",
                   word.c_str(), names.c_str());
      return aspect::cli::kBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "aspect: %s (see aspect --help)\n", e.what());
    return aspect::cli::kBadInput;
  } catch (const aspect::cli::BadInput& e) {
    std::fprintf(stderr, "aspect: %s\n", e.message.c_str());
    return aspect::cli::kBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "aspect: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aspect: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
