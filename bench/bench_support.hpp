#pragma once
// What the plain (non Google Benchmark) benchmark programs share.

#include <cstdio>
#include <exception>

namespace frustum3d {

/// Runs a benchmark's body; an exception becomes "PROGRAM: message" on stderr and exit status 1.
inline int GuardedMain(const char* program, int (*run)(int, char**), int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", program, e.what());
        return 1;
    }
}

}  // namespace frustum3d
