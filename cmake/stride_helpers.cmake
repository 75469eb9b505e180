# stride_add_subdirectories(): adds every direct subfolder that has a CMakeLists.txt,
# in sorted order, so each concern (one folder) registers its own targets.
# STRIDE_SKIP_DIRS (folder names) leaves some out, e.g. while one is half-written.
set(STRIDE_SKIP_DIRS "" CACHE STRING "module folders to leave out of the build")
function(stride_add_subdirectories)
  file(GLOB children LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
  list(SORT children)
  foreach(child IN LISTS children)
    if(child IN_LIST STRIDE_SKIP_DIRS)
      continue()
    endif()
    if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${child}" AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt")
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()

# stride_add_test(NAME name SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered with CTest as a single test (fast, simple),
# labelled so that `ctest -L unit` / `-LE long` select it.
function(stride_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${T_NAME} PRIVATE STRIDE_SOURCE_DIR="${STRIDE_SOURCE_DIR}"
                                               STRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} --gtest_brief=1)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
                       WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
endfunction()

# stride_add_bench(NAME name SOURCES ... LIBS ...)
function(stride_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS} benchmark::benchmark)
  target_include_directories(${B_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(${B_NAME} PRIVATE STRIDE_SOURCE_DIR="${STRIDE_SOURCE_DIR}"
                                               STRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
endfunction()
