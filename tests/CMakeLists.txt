find_package(GTest REQUIRED)
include(GoogleTest)

# One test file per stage; each becomes its own executable so failures are easy to place.
file(GLOB FRUSTUM3D_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_library(frustum3d_test_support STATIC testing_support.cpp)
target_link_libraries(frustum3d_test_support PUBLIC frustum3d_viz frustum3d_workflows frustum3d_eval frustum3d_proposals frustum3d_synth
                      frustum3d_datasets GTest::gtest nlohmann_json::nlohmann_json)
target_compile_definitions(frustum3d_test_support PUBLIC
    FRUSTUM3D_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    FRUSTUM3D_BINARY_DIR="${CMAKE_BINARY_DIR}")
frustum3d_target_options(frustum3d_test_support)
# Labels: `ctest -L unit` (well under a minute), `real-data` (needs ../shared; skips without it),
# `slow` (over ~5 s each) and `browser` (headless Chromium). A test is `unit` unless its name
# matches one of the gtest patterns below; `./build.sh test` runs every label.
set(FRUSTUM3D_REAL_DATA_TESTS
    "Cli.*Real*:Cli.DetectWritesKittiResultsForEveryFrame:Dbscan.RealKitti*:YoloDetector.*:\
DnnProposalSource.*:EsfPclReference.*:Ground.RealKittiScan:GtProposals.*FrustumsHoldTheBoxPoints:\
KittiDataset.TestingSplitHasNoLabels:KittiReal.*:KittiEvalReports.JsonAndTableCarryEveryNumber:\
KittiEvalReal.*:NuScenesSample.*:NuScenesPandaset.*:NuScenesDetectionPandaset.*:\
NuScenesGroundTruth.RealNuScenesKeyframe:GroundMap.Real*:Results.Kitti*:Workflows.PaperProtocolOnPandaSet:\
Viewer.ViewOnReal*:PlausibilityReal.*")
set(FRUSTUM3D_SLOW_TESTS
    "SynthWriter.EverySeedWritesADataset:SynthTraining.*:Box3D.AgreesWithMonteCarloOnRandomPairs:\
Viewer.ViewCommandOnASyntheticFrame:KillMidRun.*:Soak.*")
set(FRUSTUM3D_BROWSER_TESTS "Report.RendersInHeadlessChromium:Viewer.*InHeadlessChromium")

# OpenMP threads (XGBoost's) sleep at their barriers instead of spinning: ctest -j runs tests side
# by side, and spinning threads of one test starve the others' (a 60 s timeout on a busy machine).
set(FRUSTUM3D_TEST_ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
foreach(source ${FRUSTUM3D_TEST_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE frustum3d_test_support GTest::gtest_main)
    frustum3d_target_options(${name})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
        TEST_FILTER "-${FRUSTUM3D_REAL_DATA_TESTS}:${FRUSTUM3D_SLOW_TESTS}:${FRUSTUM3D_BROWSER_TESTS}"
        PROPERTIES LABELS unit TIMEOUT 60 ENVIRONMENT ${FRUSTUM3D_TEST_ENVIRONMENT})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${FRUSTUM3D_REAL_DATA_TESTS}"
        PROPERTIES LABELS real-data TIMEOUT 300 ENVIRONMENT ${FRUSTUM3D_TEST_ENVIRONMENT})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${FRUSTUM3D_SLOW_TESTS}"
        PROPERTIES LABELS slow TIMEOUT 600 ENVIRONMENT ${FRUSTUM3D_TEST_ENVIRONMENT})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${FRUSTUM3D_BROWSER_TESTS}"
        PROPERTIES LABELS browser TIMEOUT 300 ENVIRONMENT ${FRUSTUM3D_TEST_ENVIRONMENT})
endforeach()

# The CLI tests run the real binary.
foreach(name test_cli test_bad_input test_viewer test_plausibility test_output_failures test_soak)
    if(TARGET ${name})
        add_dependencies(${name} frustum3d)
    endif()
endforeach()

# The viewer's browser test clicks through the DevTools protocol with Node (found with npm).
if(TARGET test_viewer)
    target_compile_definitions(test_viewer PRIVATE FRUSTUM3D_NODE="${FRUSTUM3D_NODE}"
        FRUSTUM3D_CLICK_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/browser/click.js")
endif()

# The SVR test compares against libsvm's own prediction.
if(TARGET test_svr)
    target_link_libraries(test_svr PRIVATE LIBSVM::LIBSVM)
endif()

# The boosted-trees test compares against XGBoost's own booster.
if(TARGET test_gbdt)
    target_link_libraries(test_gbdt PRIVATE XGBoost::XGBoost)
endif()

# The 2D detector tests need OpenCV (and the Darknet cfg's limits and fuzz targets).
foreach(name test_dnn_detector test_input_limits test_fuzz_regressions)
    if(TARGET ${name})
        target_link_libraries(${name} PRIVATE frustum3d_detectors2d)
    endif()
endforeach()

# The fuzzers' reproducers run through the harnesses' targets (tests/fuzz/fuzz_targets.hpp).
foreach(name test_fuzz_regressions)
    if(TARGET ${name})
        target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
        target_compile_definitions(${name} PRIVATE
            FRUSTUM3D_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")
    endif()
endforeach()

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
                         PROPERTIES LABELS unit TIMEOUT 60)
    set_tests_properties(Layers.CheckReportsABreach PROPERTIES WILL_FAIL TRUE)
endif()
