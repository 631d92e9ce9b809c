# Strict warnings and optional sanitizers for the project's own targets only.
function(frustum3d_target_options target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
    if(FRUSTUM3D_SANITIZE)
        # GCC's maybe-uninitialized analysis is unreliable under the sanitizers' instrumentation
        # (false alarms in std::function inside std::regex at -O1), so it is off here only.
        target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined
                                                 -Wno-maybe-uninitialized)
        target_link_options(${target} PUBLIC -fsanitize=address,undefined)
    endif()
    if(FRUSTUM3D_BUILD_FUZZ)
        # Coverage for libFuzzer plus ASan + UBSan; UB aborts so that the fuzzer sees it.
        target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                                 -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
        target_link_options(${target} PUBLIC -fsanitize=fuzzer-no-link,address,undefined)
    endif()
endfunction()
