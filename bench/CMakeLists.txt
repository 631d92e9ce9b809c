find_package(benchmark REQUIRED)
file(GLOB FRUSTUM3D_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${FRUSTUM3D_BENCH_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE frustum3d_workflows frustum3d_eval frustum3d_proposals frustum3d_synth
                          frustum3d_datasets
                          benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE FRUSTUM3D_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared")
    frustum3d_target_options(${name})
endforeach()

# The cost curve draws its plot with the viz library.
if(TARGET bench_learners)
    target_link_libraries(bench_learners PRIVATE frustum3d_viz)
endif()

# The 2D detector benchmark needs OpenCV.
if(TARGET bench_detector2d)
    target_link_libraries(bench_detector2d PRIVATE frustum3d_detectors2d)
    target_link_libraries(bench_pipeline PRIVATE frustum3d_detectors2d)
endif()

# The CLI test runs bench_pipeline --json on the tiny fixture.
if(TARGET test_cli AND TARGET bench_pipeline)
    add_dependencies(test_cli bench_pipeline)
endif()
