# The frustum3d Python package: build/python/frustum3d/ holds the compiled module (pybind11)
# _core.<abi>.so, which frustum3d/__init__.py re-exports, and the pure-Python modules of
# python/frustum3d/ (frustum3d.distributed: observe and train on Dask). Importable with
# PYTHONPATH=build/python; `cmake --install build --component python` copies the package into
# FRUSTUM3D_PYTHON_INSTALL_DIR (relative to the install prefix). Found by Frustum3dPython.cmake.
if(NOT FRUSTUM3D_PYTHON_FOUND)
    list(JOIN FRUSTUM3D_PYTHON_MISSING ", " _missing)
    message(FATAL_ERROR "FRUSTUM3D_BUILD_PYTHON is ON but ${_missing} not found for "
                        "${Python3_EXECUTABLE}: apt-get install pybind11-dev python3-dev "
                        "python3-numpy, or configure with -DFRUSTUM3D_BUILD_PYTHON=OFF")
endif()

# A shared module links the static libraries: they need position-independent code.
set_target_properties(frustum3d_core frustum3d_io frustum3d_datasets frustum3d_proposals
                      frustum3d_eval frustum3d_workflows PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB FRUSTUM3D_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO or stripping, the project's Release flags as everywhere else.
pybind11_add_module(frustum3d_python MODULE NO_EXTRAS ${FRUSTUM3D_PYTHON_SOURCES})
# The module is `frustum3d._core` (the target name `frustum3d` is the command-line tool's).
set(_package_dir ${CMAKE_CURRENT_BINARY_DIR}/frustum3d)
set_target_properties(frustum3d_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${_package_dir}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# pybind11 and numpy as system headers: their warnings are not ours to fix under -Werror.
target_include_directories(frustum3d_python SYSTEM PRIVATE ${pybind11_INCLUDE_DIRS}
                           ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
target_link_libraries(frustum3d_python PRIVATE frustum3d_workflows frustum3d_eval
                      frustum3d_proposals frustum3d_datasets frustum3d_io frustum3d_core
                      nlohmann_json::nlohmann_json)
target_compile_definitions(frustum3d_python PRIVATE
                           FRUSTUM3D_VERSION="${PROJECT_VERSION}")
frustum3d_target_options(frustum3d_python)

set(FRUSTUM3D_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Folder of the installed frustum3d module (relative: to the install prefix)")
# The package's Python files, copied beside _core whenever they change (the build tree is then
# the installed layout).
file(GLOB FRUSTUM3D_PYTHON_PACKAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/frustum3d/*.py)
set(_copied "")
foreach(source ${FRUSTUM3D_PYTHON_PACKAGE})
    get_filename_component(_name ${source} NAME)
    add_custom_command(OUTPUT ${_package_dir}/${_name}
                       COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source}
                               ${_package_dir}/${_name}
                       DEPENDS ${source} COMMENT "frustum3d package: ${_name}")
    list(APPEND _copied ${_package_dir}/${_name})
endforeach()
add_custom_target(frustum3d_python_package ALL DEPENDS ${_copied})
add_dependencies(frustum3d_python frustum3d_python_package)
install(TARGETS frustum3d_python LIBRARY DESTINATION ${FRUSTUM3D_PYTHON_INSTALL_DIR}/frustum3d
        COMPONENT python)
install(FILES ${FRUSTUM3D_PYTHON_PACKAGE} DESTINATION ${FRUSTUM3D_PYTHON_INSTALL_DIR}/frustum3d
        COMPONENT python)

# pytest through ctest, with Debian's interpreter and the module of this build tree. An exit
# status of 77 (tests/conftest.py: every test skipped, e.g. ../shared absent) is a skip.
if(FRUSTUM3D_BUILD_TESTS)
    set(_shared "${CMAKE_SOURCE_DIR}/../shared")
    set(_environment "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1"
                     "FRUSTUM3D_CLI=$<TARGET_FILE:frustum3d>" "FRUSTUM3D_SHARED_DIR=${_shared}")
    if(FRUSTUM3D_SANITIZE)
        # The interpreter is not instrumented: ASan's runtime must be loaded first, and libstdc++
        # with it (else ASan finds no __cxa_throw to intercept); Python's own allocations leak.
        foreach(library libasan.so libstdc++.so)
            execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${library}
                            OUTPUT_VARIABLE _path OUTPUT_STRIP_TRAILING_WHITESPACE)
            list(APPEND _preload ${_path})
        endforeach()
        list(JOIN _preload ":" _preload)
        list(APPEND _environment "LD_PRELOAD=${_preload}" "ASAN_OPTIONS=detect_leaks=0")
    endif()
    function(frustum3d_add_pytest name file label timeout)
        add_test(NAME ${name}
                 COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
                         ${CMAKE_CURRENT_SOURCE_DIR}/tests/${file}
                 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
        set_tests_properties(${name} PROPERTIES LABELS "${label};python" TIMEOUT ${timeout}
            SKIP_RETURN_CODE 77 ENVIRONMENT "${_environment}")
    endfunction()
    frustum3d_add_pytest(Python.Unit test_unit.py unit 120)
    # The binding's array and value conversions fuzzed (issue 41), each entry point's loop in its
    # own interpreter so that a crash names the entry point and the case; about 45 s.
    frustum3d_add_pytest(Python.FuzzArrays test_fuzz_arrays.py unit 180)
    frustum3d_add_pytest(Python.RealKitti test_kitti.py real-data 300)
    frustum3d_add_pytest(Python.RealPandaSet test_pandaset.py real-data 300)
    # frustum3d.distributed on a Dask LocalCluster (python3-distributed, python3-dask,
    # python3-xgboost; skipped without them), and tools/slurm_observe_train.sh on a Slurm started
    # by the test (slurm-wlm, root; skipped, saying why, where it cannot start).
    frustum3d_add_pytest(Python.Distributed test_distributed.py unit 300)
    # About 5 min: 18 boosted-tree fits through xgboost.dask, each paying its histogram allreduce.
    frustum3d_add_pytest(Python.DistributedPandaSet test_distributed_pandaset.py real-data 600)
    frustum3d_add_pytest(Python.Slurm test_slurm.py slurm 300)
endif()
