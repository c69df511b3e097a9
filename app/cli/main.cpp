// relievo-cli: batch and headless front end (OSMesa, no display needed). Each subcommand is in
// its own file (cli/Commands.hpp); this file only parses and maps errors to exit codes.
#include "cli/Commands.hpp"

#include "core/Error.hpp"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
    using namespace relievo::cli;
    CLI::App app{"Relievo command line: relief textures, headless rendering and benchmarks"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "relievo-cli 0.1.0");

    Commands commands;
    addNormalsCommand(app, commands);
    addReliefCommand(app, commands);
    addLightsCommand(app, commands);
    addProbeCommand(app, commands);
    addConemapCommand(app, commands);
    addAlbedoCommand(app, commands);
    addRenderCommand(app, commands);
    addBenchCommand(app, commands);
    addDemoCommand(app, commands);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "relievo-cli: error: " << e.what() << "\n";
        return 2;  // every usage error alike; failures of the work itself exit 1
    }

    try {
        for (const Command& c : commands)
            if (c.subcommand->parsed()) return c.run();
    } catch (const relievo::Error& e) {
        std::cerr << "relievo-cli: error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "relievo-cli: error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
