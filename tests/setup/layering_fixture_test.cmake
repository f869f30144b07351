# layering_check.cmake must catch crossing includes: a scratch tree with one allowed include and
# four crossing ones (ik -> engine, world -> world/collision, render -> ik, a relative path up);
# the check must fail and name each file:line, and not the allowed one.
#   cmake -DWORK_DIR=<scratch> -DCHECK=<layering_check.cmake> -P layering_fixture_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
file(WRITE "${WORK_DIR}/ik/a.h" "#pragma once\n\n#include \"ik/b.h\"\n#include \"engine/simulator.h\"\n")
file(WRITE "${WORK_DIR}/world/c.cc" "#include <vector>\n#include \"world/collision/obstacles.h\"\n")
file(WRITE "${WORK_DIR}/render/d.cc"
  "#include \"ik/errors.h\"\n#include \"world/robot_model.h\"\n#include \"ik/kinematic_chain.h\"\n")
file(WRITE "${WORK_DIR}/scenarios/e.cc" "#include \"../world/robot_model.h\"\n")
execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${WORK_DIR} -P ${CHECK}
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(REMOVE_RECURSE "${WORK_DIR}")
set(all "${out}${err}")
if(result EQUAL 0)
  message(FATAL_ERROR "the layering check passed a tree with crossing includes:\n${all}")
endif()
foreach(expected "ik/a.h:4: #include \"engine/simulator.h\""
        "world/c.cc:2: #include \"world/collision/obstacles.h\""
        "render/d.cc:3: #include \"ik/kinematic_chain.h\""
        "scenarios/e.cc:1: #include \"../world/robot_model.h\": a relative path up")
  string(FIND "${all}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the layering check does not report '${expected}':\n${all}")
  endif()
endforeach()
foreach(unexpected "ik/b.h" "render/d.cc:1" "render/d.cc:2")
  string(FIND "${all}" "${unexpected}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "the layering check reports the allowed '${unexpected}':\n${all}")
  endif()
endforeach()
