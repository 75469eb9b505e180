# Ipopt reference and random problem families, shared with bench/qp.
add_library(stride_qp_testing STATIC ipopt_qp.cc random_qp.cc)
target_include_directories(stride_qp_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stride_qp_testing PUBLIC Eigen3::Eigen PkgConfig::IPOPT)

stride_add_test(NAME test_qp SOURCES dense_qp_test.cc dense_qp_block_hessian_test.cc LIBS stride_qp stride_qp_testing)

# Solve() must not allocate. The solver source (and the Eigen-only problem generator)
# is compiled into this target with EIGEN_RUNTIME_NO_MALLOC and without NDEBUG, so
# Eigen's allocation assertion is live inside the solver; nothing compiled without
# the guard is linked, so no unguarded copy of Eigen's inline allocator can win.
stride_add_test(NAME test_qp_no_malloc
                SOURCES dense_qp_no_malloc_test.cc random_qp.cc
                        ${PROJECT_SOURCE_DIR}/controller/qp/dense_qp.cc
                        ${PROJECT_SOURCE_DIR}/controller/qp/block_cholesky.cc
                LIBS Eigen3::Eigen)
target_include_directories(test_qp_no_malloc PRIVATE ${PROJECT_SOURCE_DIR}/controller
                                                     ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_qp_no_malloc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(test_qp_no_malloc PRIVATE -UNDEBUG)
