// `autorvo`: the headless command-line tool.
#include <CLI/CLI.hpp>
#include <iostream>
#include <thread>

#include "engine/core/build_info.hpp"
#include "autorvo/registry.hpp"
#include "headless/bench_command.hpp"
#include "headless/cli.hpp"
#include "headless/calibrate_command.hpp"
#include "headless/evaluate_command.hpp"
#include "headless/generate_command.hpp"
#include "headless/suite_command.hpp"
#include "headless/sweep_command.hpp"

using namespace arvo;

namespace {

void addSceneOptions(CLI::App* cmd, cli::SceneOptions& o, bool with_run_controls) {
  cmd->add_option("scene", o.scene_path, "scene JSON file")->required();
  cmd->add_option("--method", o.method, "navigation method (see list-methods); default: the scene's");
  cmd->add_option("--seed", o.seed, "random seed; default: the scene's");
  cmd->add_option("--set", o.sets, "override a parameter, key=value (repeatable; see list-params)");
  cmd->add_option("--params", o.params_file, "JSON parameter file (name -> value), applied before --set");
  cmd->add_option("--assets", o.assets_dir, "load agent types from this folder instead of the built-in assets");
  if (with_run_controls) {
    cmd->add_option("--duration", o.duration, "simulated seconds; default: the scene's duration");
    cmd->add_option("--steps", o.steps, "number of integration steps (overrides --duration)");
    cmd->add_option("--threads", o.threads, "decide-phase threads; 0 = all cores (results do not depend on it)")
        ->capture_default_str();
  }
}

}  // namespace

int main(int argc, char** argv) {
  registerAll();
  std::string command_line;
  for (int i = 0; i < argc; ++i) {
    if (i) command_line += ' ';
    command_line += argv[i];
  }

  CLI::App app{"autorvo: dense lane-free heterogeneous traffic (AutoRVO, CND, ORCA)"};
  app.set_version_flag("--version", buildVersion());
  app.require_subcommand(1);

  cli::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand("run", "simulate a scene and write trajectories.csv, run.json, metrics.json");
  addSceneOptions(run_cmd, run.scene, true);
  run_cmd->add_option("--out", run.out_dir, "output folder; default: out/<scene>-<method>");
  run_cmd->add_option("--record-every", run.record_every, "write every K-th step to trajectories.csv")
      ->capture_default_str()->check(CLI::PositiveNumber);
  run_cmd->add_flag("--compress", run.compress,
                    "write trajectories.csv.gz (gzip) instead of trajectories.csv");
  run_cmd->add_flag("--quiet,-q", run.quiet, "print nothing but errors");
  cli::addFrameOptions(run_cmd, run.frames);

  cli::SceneOptions validate;
  CLI::App* validate_cmd = app.add_subcommand("validate", "check a scene and report every error (exit 3 if any)");
  addSceneOptions(validate_cmd, validate, false);

  CLI::App* methods_cmd = app.add_subcommand("list-methods", "print the registered navigation methods");
  bool params_json = false;
  CLI::App* params_cmd = app.add_subcommand("list-params", "print the parameter table");
  params_cmd->add_flag("--json", params_json, "as JSON");
  CLI::App* schema_cmd = app.add_subcommand("schema", "print the JSON schema of scene files");
  cli::RenderCommands render_cmds;
  render_cmds.add(app);
  cli::ImportCommands import_cmds;
  import_cmds.add(app);
  cli::BenchCommands bench_cmds;
  bench_cmds.add(app);
  cli::FigureCommands figure_cmds;
  figure_cmds.add(app);
  cli::EvaluateCommands evaluate_cmds;
  evaluate_cmds.add(app, command_line);
  cli::CalibrateCommands calibrate_cmds;
  calibrate_cmds.add(app, command_line);
  cli::SweepCommands sweep_cmds;
  sweep_cmds.add(app, command_line);
  cli::SuiteCommands suite_cmds;
  suite_cmds.add(app, command_line);
  cli::SceneFromRunCommand from_run_cmd;
  from_run_cmd.add(app);
  cli::GenerateCommand generate_cmd;
  generate_cmd.add(app);
  cli::InspectCommand inspect_cmd;
  inspect_cmd.add(app, [](CLI::App* cmd, cli::SceneOptions& o) { addSceneOptions(cmd, o, false); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? cli::kOk : cli::kUsage;
  }
  if (run.scene.threads <= 0)
    run.scene.threads = std::max(1u, std::thread::hardware_concurrency());

  try {
    if (*run_cmd) return cli::runCommand(run, command_line);
    if (*validate_cmd) return cli::validateCommand(validate);
    if (*methods_cmd) return cli::listMethodsCommand();
    if (*params_cmd) return cli::listParamsCommand(params_json);
    if (*schema_cmd) return cli::schemaCommand();
    if (const int rc = render_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = import_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = bench_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = figure_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = evaluate_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = calibrate_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = sweep_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = suite_cmds.dispatch(); rc >= 0) return rc;
    if (const int rc = from_run_cmd.dispatch(); rc >= 0) return rc;
    if (const int rc = generate_cmd.dispatch(); rc >= 0) return rc;
    if (const int rc = inspect_cmd.dispatch(); rc >= 0) return rc;
  } catch (const InputErrors& e) {
    cli::printInputErrors(e);
    return cli::kInvalidInput;
  } catch (const cli::UsageError& e) {
    std::cerr << "autorvo: " << e.what() << "\n";
    return cli::kUsage;
  } catch (const std::exception& e) {
    std::cerr << "autorvo: error: " << e.what() << "\n";
    return cli::kRuntimeFailure;
  }
  return cli::kUsage;
}
