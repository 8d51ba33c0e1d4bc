// Each subcommand of `thirdeye` lives in its own file under app/commands and
// registers itself on the CLI11 app through one Add*Command function, called
// from main.cc. A command's callback returns the exit code: 0 ok, 1 failure,
// 2 usage (InputError thrown from a callback is reported by main as exit 1).
#pragma once

#include <CLI/CLI.hpp>

namespace thirdeye::app {

// The exit code a subcommand's callback left for main.
int& ExitCode();

void AddListCommand(CLI::App& app);       // list.cc
void AddMatchCommand(CLI::App& app);      // match.cc
void AddEvaluateCommand(CLI::App& app);   // evaluate.cc
void AddValidateCommand(CLI::App& app);   // validate.cc
void AddDemoCommand(CLI::App& app);       // demo.cc
void AddRenderCommand(CLI::App& app);     // render.cc
void AddCalibrateCommand(CLI::App& app);  // calibrate.cc
void AddRectifyCommand(CLI::App& app);    // rectify.cc
// run, run-job and report (run.cc); argv is recorded in the run metadata.
void AddRunCommands(CLI::App& app, int argc, char** argv);

}  // namespace thirdeye::app
