# libFuzzer harnesses: one fuzz_<target>.cpp per parser of outside input, each its own program
# (libFuzzer wants one entry point per binary). Built only with FRUSTUM3D_BUILD_FUZZ (Clang), the
# project's libraries then carry -fsanitize=fuzzer-no-link,address,undefined. ./build.sh fuzz runs
# them.
file(GLOB FRUSTUM3D_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_custom_target(fuzz)
foreach(source ${FRUSTUM3D_FUZZ_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE frustum3d_detectors2d frustum3d_proposals
                          frustum3d_datasets frustum3d_io frustum3d_core)
    target_compile_options(${name} PRIVATE -Wall -Wextra -Werror -fno-omit-frame-pointer
                           -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    add_dependencies(fuzz ${name})
endforeach()
