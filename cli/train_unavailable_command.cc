// mjbench train in a build without libtorch (-DMJBENCH_WITH_TORCH=OFF): the command exists so that
// `mjbench train` says why it cannot run instead of "unknown subcommand".
#include <stdexcept>

#include "cli/commands.h"

namespace mjbench::cli {

void AddTrainCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("train", "Train Flow2Act (not in this build: it was built without libtorch)");
  cmd->allow_extras();
  cmd->callback([] {
    throw std::runtime_error(
        "train: this mjbench was built without libtorch (MJBENCH_WITH_TORCH=OFF); Flow2Act training and the "
        "flow2act/flowmatch policies need a build with it (install libtorch-dev and configure with "
        "-DMJBENCH_WITH_TORCH=ON)");
  });
}

}  // namespace mjbench::cli
