// SPDX-License-Identifier: MIT
// accelcal: calibrate accelerometers and turn their readings into orientation.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>

#include "accelcal/calibration/robust_fit.hpp"
#include "accelcal/version.hpp"
#include "command.hpp"

namespace accelcal::tool {

Subcommand register_simulate(CLI::App& parent);
Subcommand register_calibrate(CLI::App& parent);
Subcommand register_apply(CLI::App& parent);
Subcommand register_fit_transient(CLI::App& parent);
Subcommand register_report(CLI::App& parent);
Subcommand register_capture(CLI::App& parent);
Subcommand register_guide(CLI::App& parent);

std::vector<Registrar> subcommands() {
  return {register_simulate, register_calibrate, register_apply, register_fit_transient,
          register_report,   register_capture,   register_guide};
}

}  // namespace accelcal::tool

int main(int argc, char** argv) {
  using namespace accelcal::tool;
  accelcal::calibration::quiet_solver_log();
  CLI::App app{
      "accelcal: calibrate 1-, 2- and 3-axis accelerometers and turn their readings into "
      "orientation.\nRun `accelcal SUBCOMMAND --help` for each subcommand's options.",
      "accelcal"};
  app.set_version_flag("--version", std::string("accelcal ") + accelcal::kVersion);
  app.require_subcommand(0, 1);

  std::vector<Subcommand> subs;
  for (Registrar add : subcommands()) subs.push_back(add(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << "\n(run `accelcal --help` for usage)\n";
    return kExitBadInput;
  }

  for (const Subcommand& sub : subs) {
    if (!sub.app->parsed()) continue;
    try {
      return sub.run();
    } catch (const ToolError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return e.code();
    } catch (const std::exception& e) {
      std::cerr << "error: internal error (a bug in accelcal, please report it): " << e.what()
                << "\n";
      return kExitInternal;
    }
  }
  std::cout << app.help();
  return app.get_subcommands().empty() && subs.empty() ? kExitOk : kExitBadInput;
}
