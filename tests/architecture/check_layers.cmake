# The layering of ../shared/design.md, checked on the source tree and on the link graph
# (cmake -DSOURCE_DIR=... -DLINK_GRAPH=... -P check_layers.cmake; a CTest test).
#
# 1. The controller depends on nothing outside controller/: no controller/ file includes
#    a header of sim/, terrain_scenes/, scenarios/, tools/, tests/ or bench/, and no
#    controller/ target links (directly or through others) a target defined outside
#    controller/. The deployed binary carries none of the testbench.
# 2. Dependencies point one way. Layers, bottom up; a file may include headers of its
#    own layer and the layers below:
#      0 controller/{common, config, hal, qp, model}
#      1 controller/{gait, foothold, motion, swing, wbc, perception, estimation}
#      2 controller/command
#      3 controller/app
#      4 terrain_scenes, scenarios/parser
#      5 sim
#      6 tools
#    tests/ and bench/ sit on top and may use everything.
cmake_minimum_required(VERSION 3.25)

set(layer_common 0)
set(layer_config 0)
set(layer_hal 0)
set(layer_qp 0)
set(layer_model 0)
foreach(m gait foothold motion swing wbc perception estimation)
  set(layer_${m} 1)
endforeach()
set(layer_command 2)
set(layer_app 3)
set(layer_terrain_scenes 4)
set(layer_scenarios 4)
set(layer_sim 5)
set(layer_tools 6)

# the layer of a source file (by its folder) and of an include "<first>/..." (controller
# headers are included without the controller/ prefix)
function(layer_of_file rel out_var)
  string(REGEX MATCH "^[^/]+" top "${rel}")
  if(top STREQUAL "controller")
    string(REGEX REPLACE "^controller/([^/]+)/.*" "\\1" module "${rel}")
    set(${out_var} "${layer_${module}}" PARENT_SCOPE)
  else()
    set(${out_var} "${layer_${top}}" PARENT_SCOPE)
  endif()
endfunction()

set(problems "")
file(GLOB_RECURSE sources RELATIVE "${SOURCE_DIR}"
     "${SOURCE_DIR}/controller/*.h" "${SOURCE_DIR}/controller/*.cc"
     "${SOURCE_DIR}/terrain_scenes/*.h" "${SOURCE_DIR}/terrain_scenes/*.cc"
     "${SOURCE_DIR}/scenarios/*.h" "${SOURCE_DIR}/scenarios/*.cc"
     "${SOURCE_DIR}/sim/*.h" "${SOURCE_DIR}/sim/*.cc"
     "${SOURCE_DIR}/tools/*.h" "${SOURCE_DIR}/tools/*.cc")
set(files_checked 0)
foreach(rel IN LISTS sources)
  math(EXPR files_checked "${files_checked} + 1")
  layer_of_file("${rel}" own)
  if(own STREQUAL "")
    list(APPEND problems "${rel}: folder has no layer (add it to tests/architecture/check_layers.cmake)")
    continue()
  endif()
  string(REGEX MATCH "^controller/" in_controller "${rel}")
  file(STRINGS "${SOURCE_DIR}/${rel}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*" "\\1" header "${line}")
    string(REGEX MATCH "^[^/]+" first "${header}")
    if(NOT header MATCHES "/")
      continue()  # a file beside it
    endif()
    if(in_controller AND first MATCHES "^(sim|terrain_scenes|scenarios|tools|tests|test_support|bench)$")
      list(APPEND problems "${rel}: includes \"${header}\": the controller depends on nothing outside controller/")
      continue()
    endif()
    if(NOT DEFINED layer_${first})
      list(APPEND problems "${rel}: includes \"${header}\" of an unknown folder '${first}'")
      continue()
    endif()
    if(layer_${first} GREATER own)
      list(APPEND problems "${rel} (layer ${own}): includes \"${header}\" of a higher layer (${layer_${first}})")
    endif()
  endforeach()
endforeach()
if(NOT DEFINED MIN_FILES)
  set(MIN_FILES 50)
endif()
if(files_checked LESS MIN_FILES)
  list(APPEND problems "only ${files_checked} source files found under ${SOURCE_DIR}: wrong SOURCE_DIR?")
endif()

# the link graph: no controller/ target reaches a target defined outside controller/
file(STRINGS "${LINK_GRAPH}" graph)
set(project_targets "")
foreach(line IN LISTS graph)
  string(REPLACE "|" ";" fields "${line}")
  list(GET fields 0 t)
  list(GET fields 1 dir)
  list(LENGTH fields n)
  set(deps "")
  if(n GREATER 2)
    list(GET fields 2 deps)
    string(REPLACE "," ";" deps "${deps}")
  endif()
  set(dir_${t} "${dir}")
  set(deps_${t} "${deps}")
  list(APPEND project_targets ${t})
endforeach()
set(controller_targets 0)
foreach(t IN LISTS project_targets)
  if(NOT dir_${t} MATCHES "^controller(/|$)")
    continue()
  endif()
  math(EXPR controller_targets "${controller_targets} + 1")
  set(seen "")
  set(queue ${deps_${t}})
  while(queue)
    list(POP_FRONT queue d)
    if(d IN_LIST seen OR NOT DEFINED dir_${d})
      continue()  # seen, or not a project target (a system library)
    endif()
    list(APPEND seen ${d})
    if(NOT dir_${d} MATCHES "^controller(/|$)")
      list(APPEND problems "target ${t} (${dir_${t}}) links ${d}, defined in ${dir_${d}}: the controller depends on nothing outside controller/")
    endif()
    list(APPEND queue ${deps_${d}})
  endwhile()
endforeach()
if(NOT DEFINED MIN_TARGETS)
  set(MIN_TARGETS 10)
endif()
if(controller_targets LESS MIN_TARGETS)
  list(APPEND problems "only ${controller_targets} controller targets in ${LINK_GRAPH}: is the graph complete?")
endif()

if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "layering violations:\n  ${text}")
endif()
message(STATUS "layers ok: ${files_checked} files, ${controller_targets} controller targets")
