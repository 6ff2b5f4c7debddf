// skelgi: coarse diffuse irradiance from a curvilinear skeleton of a scene's void.
#include <cstdio>
#include <new>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "tools/skelgi/commands.h"

namespace skelgi::cli {

int fail(const Error& error) { return fail(error.message); }
int fail(const std::string& message) {
    fmt::print(stderr, "skelgi: error: {}\n", message);
    return 1;
}

}  // namespace skelgi::cli

int main(int argc, char** argv) {
    using namespace skelgi::cli;
    CLI::App app{"skelgi: coarse irradiance from a curvilinear skeleton of the void"};
    app.require_subcommand(1);
    std::vector<Command> commands;
    // Subcommands, in the order a user meets them.
    // (each add_*_command lives in cmd_<name>.cpp)
    //@commands
    commands.push_back(add_bench_command(app));
    commands.push_back(add_skeleton_command(app));
    commands.push_back(add_estimate_command(app));
    commands.push_back(add_info_command(app));
    commands.push_back(add_render_command(app));
    commands.push_back(add_view_command(app));
    commands.push_back(add_reference_command(app));
    commands.push_back(add_icache_command(app));
    commands.push_back(add_compare_command(app));
    commands.push_back(add_sweep_command(app));
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 1;
    }
    for (const Command& c : commands) {
        if (!c.app->parsed()) continue;
        try {
            return c.run();
        } catch (const std::bad_alloc&) {
            // A host allocation the memory budget checks did not foresee (e.g. under a ulimit).
            return fail(std::string(c.app->get_name()) + ": out of memory (try a smaller --res, image or scene)");
        }
    }
    return fail("no subcommand given");
}
