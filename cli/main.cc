// mjbench: RLBench-style manipulation benchmarks on MuJoCo.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#ifdef MJBENCH_WITH_TORCH
#include "policy/flow2act/register.h"
#endif

int main(int argc, char** argv) {
  CLI::App app{"mjbench: RLBench-style keyframe manipulation benchmarks on MuJoCo, headless"};
  app.require_subcommand(1);
#ifdef MJBENCH_WITH_TORCH
  mjbench::flow2act::RegisterFlow2ActPoliciesOnDemand();  // before the commands list the policy names
#endif
  mjbench::cli::AddRenderCommand(app);
  mjbench::cli::AddTasksCommand(app);
  mjbench::cli::AddDemosCommand(app);
  mjbench::cli::AddEvalCommand(app);
  mjbench::cli::AddSweepCommand(app);
  mjbench::cli::AddStatusCommand(app);
  mjbench::cli::AddTablesCommand(app);
  mjbench::cli::AddReportCommand(app);
  mjbench::cli::AddTrainCommand(app);
  mjbench::cli::AddExportCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command that printed its outcome and fails without a message (tasks check)
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "mjbench: %s (see mjbench --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mjbench: %s\n", e.what());
    return 1;
  }
  return 0;
}
