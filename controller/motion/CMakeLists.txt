add_library(stride_motion
  motion_config.cc
  quintic_spline.cc
  kinematic_constraint.cc
  zmp_constraint.cc
  motion_problem.cc
  motion_problem_setup.cc
  sqp_solver.cc
  torso_control.cc)
target_include_directories(stride_motion PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_motion PUBLIC stride_gait stride_config stride_qp Eigen3::Eigen)

# Ipopt reference backend (tests, benchmarks); kept out of the controller's core target
add_library(stride_motion_ipopt ipopt_backend.cc)
target_include_directories(stride_motion_ipopt PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_motion_ipopt PUBLIC stride_motion PkgConfig::IPOPT)

# config-selected backend (sqp | ipopt): the planner's entry point
add_library(stride_motion_optimizer motion_optimizer.cc)
target_include_directories(stride_motion_optimizer PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_motion_optimizer PUBLIC stride_motion stride_motion_ipopt)
