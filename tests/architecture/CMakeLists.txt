# the layering of the design (tests/architecture/check_layers.cmake says which)
add_test(NAME test_architecture_layers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DLINK_GRAPH=${CMAKE_BINARY_DIR}/link_graph.txt
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(test_architecture_layers PROPERTIES LABELS unit)

# the checker itself, on a fixture tree: a controller file that includes a sim header,
# and a controller target that reaches a terrain_scenes target through another one
add_test(NAME test_architecture_layers_catches_violation
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/violation_tree
                 -DLINK_GRAPH=${CMAKE_CURRENT_SOURCE_DIR}/violation_tree/link_graph.txt -DMIN_FILES=1 -DMIN_TARGETS=1
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(test_architecture_layers_catches_violation PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "controller/app/uses_sim.cc: includes \"sim/sim_loop.h\".*target stride_app \\(controller/app\\) links stride_scene_helper")
