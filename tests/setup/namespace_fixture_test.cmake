# namespace_check.cmake must catch namespaces that do not match their folder: a scratch tree with
# five wrong openings (a child folder in its parent's namespace, a parent folder in its child's,
# a removed namespace, a file other than ik/errors.h in namespace reflex, a block that defines a
# type in another folder's namespace) beside allowed ones (the folder's namespace, ::detail,
# ik/errors.h in reflex, forward declarations of another folder's types, anonymous namespaces);
# the check must fail and name each wrong file:line, and none of the allowed ones.
#   cmake -DWORK_DIR=<scratch> -DCHECK=<namespace_check.cmake> -P namespace_fixture_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
file(WRITE "${WORK_DIR}/ik/qp/a.h"
  "#pragma once\n\nnamespace reflex::ik {\nstruct A {};\n}  // namespace reflex::ik\n")
file(WRITE "${WORK_DIR}/ik/errors.h" "#pragma once\n\nnamespace reflex {\nstruct E {};\n}  // namespace reflex\n")
file(WRITE "${WORK_DIR}/world/b.cc"
  "namespace reflex::world {\nnamespace {\nint x = 0;\n}  // namespace\n}  // namespace reflex::world\n"
  "namespace reflex::world::collision {\nint y = 0;\n}  // namespace reflex::world::collision\n")
file(WRITE "${WORK_DIR}/engine/plant/c.h"
  "#pragma once\n\n// forward declarations\nnamespace reflex::world::collision {\nclass CollisionWorld;\n"
  "struct ProximityPair;\n}  // namespace reflex::world::collision\n"
  "namespace reflex::ik { struct TipReference; }\n"
  "namespace reflex::engine::plant {\nnamespace detail {\nint z = 0;\n}  // namespace detail\n"
  "}  // namespace reflex::engine::plant\n"
  "namespace reflex::engine::plant::detail {\nint w = 0;\n}  // namespace reflex::engine::plant::detail\n")
file(WRITE "${WORK_DIR}/scenarios/d.cc"
  "#include <string>\n\nnamespace reflex::suite {\nint Main();\n}  // namespace reflex::suite\n")
file(WRITE "${WORK_DIR}/render/e.h" "#pragma once\nnamespace reflex {\nint F();\n}  // namespace reflex\n")
file(WRITE "${WORK_DIR}/scenarios/loader/f.h"
  "#pragma once\nnamespace reflex::engine {\nstruct Scenario;\nstruct Defined {};\n}  // namespace reflex::engine\n"
  "namespace reflex::scenarios::loader {\n}  // namespace reflex::scenarios::loader\n")
execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${WORK_DIR} -P ${CHECK}
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(REMOVE_RECURSE "${WORK_DIR}")
set(all "${out}${err}")
string(REGEX REPLACE "\n +" " " all "${all}")  # CMake wraps long messages
if(result EQUAL 0)
  message(FATAL_ERROR "the namespace check passed a tree with wrong namespaces:\n${all}")
endif()
foreach(expected "ik/qp/a.h:3: namespace reflex::ik: expected reflex::ik::qp"
        "world/b.cc:6: namespace reflex::world::collision: expected reflex::world"
        "scenarios/d.cc:3: namespace reflex::suite: expected reflex::scenarios"
        "render/e.h:2: namespace reflex: expected reflex::render"
        "scenarios/loader/f.h:2: namespace reflex::engine: expected reflex::scenarios::loader")
  string(FIND "${all}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the namespace check does not report '${expected}':\n${all}")
  endif()
endforeach()
foreach(unexpected "ik/errors.h:" "world/b.cc:1:" "engine/plant/c.h:" "scenarios/loader/f.h:6:")
  string(FIND "${all}" "${unexpected}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "the namespace check reports the allowed '${unexpected}':\n${all}")
  endif()
endforeach()
