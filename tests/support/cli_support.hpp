#pragma once
// Running the frustum3d binary of this build tree (the tests of tests/cli/ and the few elsewhere
// that check what the command line says). Links no library: the binary is a separate process.

#include <string>

#include "testing_support.hpp"

namespace frustum3d::testing {

/// What a run of the frustum3d binary of this build tree gave.
struct CliRun {
    int exit_code = -1;
    std::string output;  ///< stdout and stderr
};

/// Runs `frustum3d ARGUMENTS` (the binary of this build tree) through the shell.
CliRun RunCli(const std::string& arguments);

}  // namespace frustum3d::testing
