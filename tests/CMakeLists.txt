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
foreach(source ${FRUSTUM3D_TEST_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE frustum3d_test_support GTest::gtest_main)
    frustum3d_target_options(${name})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# The CLI test runs the real binary.
if(TARGET test_cli)
    add_dependencies(test_cli frustum3d)
endif()

# The SVR test compares against libsvm's own prediction.
if(TARGET test_svr)
    target_link_libraries(test_svr PRIVATE LIBSVM::LIBSVM)
endif()

# The 2D detector tests need OpenCV.
foreach(name test_dnn_detector)
    if(TARGET ${name})
        target_link_libraries(${name} PRIVATE frustum3d_detectors2d)
    endif()
endforeach()
