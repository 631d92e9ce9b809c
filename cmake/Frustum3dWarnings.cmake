# Strict warnings and optional sanitizers for the project's own targets only.
function(frustum3d_target_options target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
    if(FRUSTUM3D_SANITIZE)
        target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
        target_link_options(${target} PUBLIC -fsanitize=address,undefined)
    endif()
    if(FRUSTUM3D_BUILD_FUZZ)
        # Coverage for libFuzzer plus ASan + UBSan; UB aborts so that the fuzzer sees it.
        target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                                 -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
        target_link_options(${target} PUBLIC -fsanitize=fuzzer-no-link,address,undefined)
    endif()
endfunction()
