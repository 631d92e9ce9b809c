find_package(GTest REQUIRED)
include(GoogleTest)

# The folders mirror src/ (tests/core/<folder>/, tests/io/, ...), plus tests/cli/ (tests that run
# the frustum3d binary) and tests/inputs/ (every parser of outside input at once). Each test file
# is its own executable, so failures are easy to place, and links only its folder's library (and,
# through it, the layers below) with the support of that level (tests/support/):
#   frustum3d_test_support      core: ../shared, scratch folders, whole files, a forward camera,
#                               the scenes two levels share (detector, scan motion, ESF)
#   frustum3d_test_support_io   io and up: DatasetErrorOf
#   frustum3d_test_support_cli  RunCli, the frustum3d binary of this build tree (no library)
add_library(frustum3d_test_support STATIC support/testing_support.cpp support/scan_scenes.cpp
            support/detector_scenes.cpp)
target_include_directories(frustum3d_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(frustum3d_test_support PUBLIC frustum3d_core GTest::gtest)
target_compile_definitions(frustum3d_test_support PUBLIC
    FRUSTUM3D_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    FRUSTUM3D_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    FRUSTUM3D_BINARY_DIR="${CMAKE_BINARY_DIR}")
frustum3d_target_options(frustum3d_test_support)

add_library(frustum3d_test_support_io INTERFACE)
target_link_libraries(frustum3d_test_support_io INTERFACE frustum3d_test_support frustum3d_io)

add_library(frustum3d_test_support_cli STATIC support/cli_support.cpp)
target_link_libraries(frustum3d_test_support_cli PUBLIC frustum3d_test_support)
frustum3d_target_options(frustum3d_test_support_cli)

# Labels: `ctest -L unit` (well under a minute), `real-data` (needs ../shared; skips without it),
# `slow` (over ~5 s each) and `browser` (headless Chromium); `./build.sh test` runs every label.
# A test is `unit` unless its file declares it otherwise, in lines of gtest patterns near its top:
#   // ctest-label real-data: Dbscan.RealKitti*
#   // ctest-label slow: SynthWriter.EverySeedWritesADataset:SynthTraining.*
# Every test also carries its folder's label: `core` and `core/<folder>`, `io`, `datasets`,
# `proposals`, `detectors2d`, `eval`, `synth`, `workflows`, `viz`, `cli`, `inputs` (ctest -L takes
# a regular expression: `-L '^io$'` leaves out core/segmentation).
#
# OpenMP threads (XGBoost's) sleep at their barriers instead of spinning: ctest -j runs tests side
# by side, and spinning threads of one test starve the others' (a 60 s timeout on a busy machine).
set(FRUSTUM3D_TEST_ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
set(FRUSTUM3D_TEST_KINDS real-data slow browser)
set(FRUSTUM3D_TEST_TIMEOUT_unit 60)
set(FRUSTUM3D_TEST_TIMEOUT_real-data 300)
set(FRUSTUM3D_TEST_TIMEOUT_slow 600)
set(FRUSTUM3D_TEST_TIMEOUT_browser 300)

# frustum3d_folder_tests(FOLDER LIBRARY...): an executable per FOLDER/test_*.cpp, linking LIBRARY
# (the folder's layer, or its support), discovered once per label its file declares.
function(frustum3d_folder_tests folder)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
    string(REGEX REPLACE "/.*" "" top "${folder}")
    set(folder_labels ${top})
    if(NOT folder STREQUAL top)
        list(APPEND folder_labels ${folder})
    endif()
    foreach(source ${sources})
        get_filename_component(name ${source} NAME_WE)
        add_executable(${name} ${source})
        target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
        frustum3d_target_options(${name})
        set(not_unit "")
        set(kinds "")
        file(STRINGS ${source} declared REGEX "^// ctest-label [a-z-]+: ")
        foreach(kind ${FRUSTUM3D_TEST_KINDS})
            set(patterns "")
            foreach(line ${declared})
                if(line MATCHES "^// ctest-label ${kind}: (.+)$")
                    string(APPEND patterns ":${CMAKE_MATCH_1}")
                endif()
            endforeach()
            if(patterns)
                string(SUBSTRING "${patterns}" 1 -1 patterns)
                string(APPEND not_unit ":${patterns}")
                gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${patterns}"
                    TEST_LIST ${name}_${kind}
                    PROPERTIES TIMEOUT ${FRUSTUM3D_TEST_TIMEOUT_${kind}}
                               ENVIRONMENT ${FRUSTUM3D_TEST_ENVIRONMENT})
                list(APPEND kinds ${kind})
            endif()
        endforeach()
        set(unit_filter "")
        if(not_unit)
            string(SUBSTRING "${not_unit}" 1 -1 not_unit)
            set(unit_filter TEST_FILTER "-${not_unit}")
        endif()
        gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${unit_filter} TEST_LIST ${name}_unit
            PROPERTIES TIMEOUT ${FRUSTUM3D_TEST_TIMEOUT_unit}
                       ENVIRONMENT ${FRUSTUM3D_TEST_ENVIRONMENT})
        # Labels are lists, which gtest_discover_tests' PROPERTIES flattens: they are set by a
        # script ctest reads after the discovered tests.
        set(script "")
        foreach(kind unit ${kinds})
            string(APPEND script "if(${name}_${kind})\n    set_tests_properties(\${${name}_${kind}}"
                   " PROPERTIES LABELS \"${kind};${folder_labels}\")\nendif()\n")
        endforeach()
        file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake "${script}")
        set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
                     ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    endforeach()
endfunction()

foreach(folder base geometry learners tracking segmentation features detector)
    frustum3d_folder_tests(core/${folder} frustum3d_test_support)
endforeach()
frustum3d_folder_tests(io frustum3d_test_support_io)
frustum3d_folder_tests(datasets frustum3d_test_support_io frustum3d_datasets)
frustum3d_folder_tests(proposals frustum3d_test_support_io frustum3d_proposals)
frustum3d_folder_tests(detectors2d frustum3d_test_support_io frustum3d_detectors2d)
frustum3d_folder_tests(eval frustum3d_test_support_io frustum3d_eval)
frustum3d_folder_tests(synth frustum3d_test_support_io frustum3d_synth)
frustum3d_folder_tests(workflows frustum3d_test_support_io frustum3d_workflows)
frustum3d_folder_tests(viz frustum3d_test_support_io frustum3d_viz)
# Every parser of outside input: the input limits and the fuzzers' reproducers and corpus.
frustum3d_folder_tests(inputs frustum3d_test_support_io frustum3d_detectors2d)
# The command line: these run the binary (and some call the libraries in-process, as apps/ does).
frustum3d_folder_tests(cli frustum3d_test_support_cli frustum3d_test_support_io frustum3d_viz
                       frustum3d_detectors2d frustum3d_synth)
foreach(name test_cli test_bad_input test_viewer test_output_failures test_soak)
    add_dependencies(${name} frustum3d)
endforeach()

# Outside tests/cli/, a test that runs the binary: the CLI's warning on impossible values, a long
# detect killed mid-run, and workflows on the simulator's datasets (written by `frustum3d synth`).
foreach(name test_plausibility test_staged_output test_synth_workflows)
    target_link_libraries(${name} PRIVATE frustum3d_test_support_cli)
    add_dependencies(${name} frustum3d)
endforeach()

# The viewer's browser test clicks through the DevTools protocol with Node (found with npm).
target_compile_definitions(test_viewer PRIVATE FRUSTUM3D_NODE="${FRUSTUM3D_NODE}"
    FRUSTUM3D_CLICK_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/browser/click.js")

# The SVR test compares against libsvm's own prediction, the boosted-trees test against XGBoost's
# own booster.
target_link_libraries(test_svr PRIVATE LIBSVM::LIBSVM)
target_link_libraries(test_gbdt PRIVATE XGBoost::XGBoost)

# The fuzzers' reproducers run through the harnesses' targets (tests/fuzz/fuzz_targets.hpp).
target_include_directories(test_fuzz_regressions PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_compile_definitions(test_fuzz_regressions PRIVATE
    FRUSTUM3D_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")

# Core's one-way folder rule (docs/ARCHITECTURE.md): the tree keeps it, and the check reports a
# file that breaks it.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
    add_test(NAME Layers.CoreFoldersAreOneWay
             COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/core_layers.py ${CMAKE_SOURCE_DIR})
    add_test(NAME Layers.CheckReportsABreach
             COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/core_layers.py
                     ${CMAKE_CURRENT_SOURCE_DIR}/data/core_layers_breach)
    set_tests_properties(Layers.CoreFoldersAreOneWay Layers.CheckReportsABreach
                         PROPERTIES LABELS "unit;tools" TIMEOUT 60)
    set_tests_properties(Layers.CheckReportsABreach PROPERTIES WILL_FAIL TRUE)
endif()
