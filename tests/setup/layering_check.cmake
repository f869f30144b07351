# The layers, checked on the #include lines: every file under ik/ world/ engine/ render/
# scenarios/ of ROOT may include only the folders its layer may see:
#   ik/errors.h (target reflex::errors)  nothing of Reflex (every layer may include it)
#   ik/qp        ik/qp
#   ik           ik, ik/qp                                  (ik: Eigen only)
#   world        world, ik, ik/qp
#   world/collision   + world/collision
#   engine, engine/plant   engine, engine/plant, world, world/collision, ik, ik/qp
#   render       render, world/robot_model.h, world/urdf_loader.h and world/named_poses.h (the
#                robot model and its named poses) only
#   scenarios    everything above
# plus ik/errors.h everywhere, and a header of the file's own folder by its bare name. A path with
# "..", or into tests/, benchmarks/ or examples/, is refused. Subfolders without a target of their
# own (e.g. ik/constraints/) belong to their parent's layer. Every violation is listed (file:line:
# the include, and which folders that layer may see), then the script fails.
#   cmake -DROOT=<repo> -P layering_check.cmake
cmake_minimum_required(VERSION 3.22)
if(NOT ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<repo> -P layering_check.cmake")
endif()
set(modules ik/qp ik world/collision world engine/plant engine render scenarios)
set(allow_ik/qp ik/qp)
set(allow_ik ik ik/qp)
set(allow_world world ik ik/qp)
set(allow_world/collision world/collision world ik ik/qp)
set(allow_engine/plant engine engine/plant world world/collision ik ik/qp)
set(allow_engine ${allow_engine/plant})
set(allow_render render world/robot_model.h world/urdf_loader.h world/named_poses.h)
set(allow_scenarios scenarios engine engine/plant world world/collision ik ik/qp render)
set(repo_folders ik world engine render scenarios tests benchmarks examples assets)

# module_of(<var> <path relative to ROOT>): the longest module folder that holds the path.
function(module_of var path)
  set(best "")
  foreach(m IN LISTS modules)
    string(LENGTH "${m}" len)
    string(LENGTH "${best}" best_len)
    if(path MATCHES "^${m}/" AND len GREATER best_len)
      set(best "${m}")
    endif()
  endforeach()
  set(${var} "${best}" PARENT_SCOPE)
endfunction()

set(violations "")
set(scanned 0)
set(checked 0)
include("${CMAKE_CURRENT_LIST_DIR}/library_sources.cmake")
reflex_library_sources(files "${ROOT}")
foreach(file IN LISTS files)
  math(EXPR scanned "${scanned} + 1")
  module_of(from "${file}")
  if(file STREQUAL "ik/errors.h")
    set(allowed "")
  else()
    set(allowed ${allow_${from}})
  endif()
  file(STRINGS "${ROOT}/${file}" all_lines)
  set(at 0)
  foreach(line IN LISTS all_lines)
    math(EXPR at "${at} + 1")
    if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"]")
      continue()
    endif()
    set(inc "${CMAKE_MATCH_1}")
    set(bad "")
    if(inc MATCHES "(^|/)\\.\\.(/|$)")
      set(bad "a relative path up")
    elseif(inc MATCHES "^([^/]+)/")
      set(first "${CMAKE_MATCH_1}")
      if(first IN_LIST repo_folders)
        math(EXPR checked "${checked} + 1")
        module_of(to "${inc}")
        if(inc STREQUAL "ik/errors.h" AND NOT file STREQUAL "ik/errors.h")
          # reflex::errors: every layer
        elseif(inc IN_LIST allowed OR (to AND to IN_LIST allowed))
          # allowed
        else()
          set(bad "${from} may include only ${allowed} and ik/errors.h")
        endif()
      endif()
    endif()
    if(bad)
      list(APPEND violations "${file}:${at}: #include \"${inc}\": ${bad}")
    endif()
  endforeach()
endforeach()
if(scanned EQUAL 0)
  message(FATAL_ERROR "no source file found under ${ROOT}/{ik,world,engine,render,scenarios}")
endif()
if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "includes that cross the layers (ik <- world <- engine <- scenarios; "
    "render sees the robot model only):\n  ${text}")
endif()
message(STATUS "layering: ${scanned} files, ${checked} Reflex includes, all in the allowed direction")
