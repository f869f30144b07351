# reflex_library_sources(<var> <root>): every .h and .cc file under the library folders (ik/
# world/ engine/ render/ scenarios/) of <root>, relative to it and sorted: the files the layering
# and namespace checks scan.
function(reflex_library_sources var root)
  set(all "")
  foreach(top ik world engine render scenarios)
    file(GLOB_RECURSE files RELATIVE "${root}" "${root}/${top}/*.h" "${root}/${top}/*.cc")
    list(APPEND all ${files})
  endforeach()
  list(SORT all)
  set(${var} "${all}" PARENT_SCOPE)
endfunction()
