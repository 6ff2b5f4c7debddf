// Each subcommand lives in its own cmd_<name>.cpp and registers itself from main.cpp.
#pragma once
#include <functional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "util/result.h"

namespace skelgi::cli {

// A registered subcommand: the CLI11 node and the function that runs it (returns the exit code).
using Runner = std::function<int()>;
struct Command {
    CLI::App* app;
    Runner run;
};

// Prints "skelgi: error: <message>" to stderr and returns exit code 1.
int fail(const Error& error);
int fail(const std::string& message);

Command add_info_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_view_command(CLI::App& app);
Command add_skeleton_command(CLI::App& app);
Command add_estimate_command(CLI::App& app);
Command add_reference_command(CLI::App& app);
Command add_compare_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_icache_command(CLI::App& app);

}  // namespace skelgi::cli
