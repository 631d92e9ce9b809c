#include "cli_support.hpp"

#include <sys/wait.h>

#include <cstdio>

namespace frustum3d::testing {

CliRun RunCli(const std::string& arguments) {
    const std::string command =
        std::string(FRUSTUM3D_BINARY_DIR) + "/frustum3d " + arguments + " 2>&1";
    CliRun run;
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr) return run;
    char buffer[4096];
    for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) run.output.append(buffer, n);
    const int status = pclose(pipe);
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return run;
}

}  // namespace frustum3d::testing
