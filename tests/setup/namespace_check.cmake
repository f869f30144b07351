# Namespaces match folders: every `namespace reflex...` opening in a .h/.cc file under ik/ world/
# engine/ render/ scenarios/ of ROOT must name the file's folder, "/" read as "::":
#   ik/qp/qp_solver.h -> reflex::ik::qp, engine/simulator.cc -> reflex::engine,
#   scenarios/loader/reader.cc -> reflex::scenarios::loader.
# Allowed besides: the folder's namespace followed by ::detail or ::internal; namespaces that do
# not start with reflex (anonymous, `namespace detail {` inside the folder's namespace, aliases);
# a block that holds only forward declarations (`struct X;`, `class X;`, `enum class X : T;`),
# the way a header names another folder's type without including it; and ik/errors.h, the
# project-wide error types (target reflex::errors), which live in namespace reflex.
# Every violation is listed (file:line: the namespace and the expected one), then the script fails.
#   cmake -DROOT=<repo> -P namespace_check.cmake
cmake_minimum_required(VERSION 3.22)
if(NOT ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<repo> -P namespace_check.cmake")
endif()

set(violations "")
set(scanned 0)
set(openings 0)
set(fwd_re "^[ \t]*((struct|class|union)[ \t]+[A-Za-z_][A-Za-z0-9_]*|enum[ \t]+class[ \t]+[A-Za-z_][A-Za-z0-9_]*[ \t]*:[ \t]*[A-Za-z_:0-9]+)[ \t]*;[ \t]*$")
include("${CMAKE_CURRENT_LIST_DIR}/library_sources.cmake")
reflex_library_sources(files "${ROOT}")
foreach(file IN LISTS files)
  math(EXPR scanned "${scanned} + 1")
  get_filename_component(dir "${file}" DIRECTORY)
  string(REPLACE "/" "::" expected "reflex::${dir}")
  if(file STREQUAL "ik/errors.h")
    set(expected "reflex")
  endif()
  file(STRINGS "${ROOT}/${file}" all_lines)
  set(at 0)
  set(pending "")  # a mismatching opening that may still turn out to hold forward declarations
  set(pending_decls 0)
  foreach(line IN LISTS all_lines)
    math(EXPR at "${at} + 1")
    if(pending)
      if(line MATCHES "^[ \t]*}")
        if(pending_decls EQUAL 0)
          list(APPEND violations "${pending}")
        endif()
        set(pending "")
        continue()
      elseif(line MATCHES "${fwd_re}")
        math(EXPR pending_decls "${pending_decls} + 1")
        continue()
      elseif(line MATCHES "^[ \t]*(//.*)?$")
        continue()
      else()
        list(APPEND violations "${pending}")
        set(pending "")
      endif()
    endif()
    if(NOT line MATCHES "^[ \t]*(inline[ \t]+)?namespace[ \t]+(reflex(::[A-Za-z0-9_:]*)?)[ \t]*{(.*)$")
      continue()
    endif()
    math(EXPR openings "${openings} + 1")
    set(ns "${CMAKE_MATCH_2}")
    set(rest "${CMAKE_MATCH_4}")
    if(ns STREQUAL expected OR ns STREQUAL "${expected}::detail"
       OR ns STREQUAL "${expected}::internal")
      continue()
    endif()
    set(message "${file}:${at}: namespace ${ns}: expected ${expected} (the folder's namespace)")
    if(rest MATCHES "^[ \t]*(((struct|class|union)[ \t]+[A-Za-z_][A-Za-z0-9_]*[ \t]*;[ \t]*)+)}")
      continue()  # namespace reflex::x { class Y; } on one line
    elseif(rest MATCHES "^[ \t]*(//.*)?$")
      set(pending "${message}")
      set(pending_decls 0)
    else()
      list(APPEND violations "${message}")
    endif()
  endforeach()
  if(pending)
    list(APPEND violations "${pending}")
  endif()
endforeach()
if(scanned EQUAL 0)
  message(FATAL_ERROR "no source file found under ${ROOT}/{ik,world,engine,render,scenarios}")
endif()
if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "namespaces that do not match their folder (ik/qp/ is reflex::ik::qp, ...; "
    "only ik/errors.h is namespace reflex; another folder's type may only be forward-declared):"
    "\n  ${text}")
endif()
message(STATUS "namespaces: ${scanned} files, ${openings} reflex namespace openings, "
  "each its folder's")
