#pragma once
// What render, bake and bench share: the options that choose a reconstruction (-k,
// --direction-bins, --yiq, --fit) and an image representation's layout (--cells, --directions,
// --pixels-per-sample),
// and the representation a command draws from (the project's baked cache when it is fresh).

#include <string>

#include "aspect/compress/image_representation.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/util/progress.h"
#include "project_session.h"

namespace aspect::cli {

struct ReconstructArgs {
  int k = 0;  // 0: the project's setting
  int bins = 3;
  bool yiq = false;
  std::string fit = "constant";
  CLI::Option* binsOption = nullptr;
};
void addReconstructOptions(CLI::App& command, ReconstructArgs& args);
// Throws BadInput for bins below k.
reconstruct::ReconstructOptions reconstructOptions(const ReconstructArgs& args,
                                                   const project::Settings& settings);

struct LayoutArgs {
  int cells = 0, directions = 0;  // 0: from the samples
  double pixelsPerSample = 0.0;   // 0: the default budget
};
void addLayoutOptions(CLI::App& command, LayoutArgs& args);
compress::BakeOptions bakeOptions(const reconstruct::ReconstructOptions& reconstruct,
                                  const LayoutArgs& layout);

// Prints "NAME: 42%" to stderr as the fraction grows (a terminal's line rewritten), and a
// newline at the end; never cancels.
ProgressCallback printProgress(std::string name);

// The representation `options` give for the session's samples: the project's cache when it was
// baked with them and reads back whole, else baked now. Says which on stdout.
compress::ImageRepresentation representationFor(const ProjectSession& session,
                                                const reconstruct::Reconstructor& reconstructor,
                                                const compress::BakeOptions& options);

}  // namespace aspect::cli
