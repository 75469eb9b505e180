add_library(stride_qp dense_qp.cc block_cholesky.cc)
target_include_directories(stride_qp PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_qp PUBLIC Eigen3::Eigen)
