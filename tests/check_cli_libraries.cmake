# Fails when rasor-cli loads, at every start, a library family that only some of its commands
# need (issue 13: a quick CLI). Qt, VTK and PCL's heavy modules come from plugins loaded on demand
# (core/common/plugin.h). ldd lists what the dynamic loader maps, transitive dependencies included.
execute_process(COMMAND ldd ${CLI} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ldd failed on ${CLI}")
endif()
foreach(family ${FORBIDDEN})
  string(REGEX MATCHALL "lib${family}[A-Za-z0-9_.-]*\\.so" hits "${out}")
  if(hits)
    list(REMOVE_DUPLICATES hits)
    message(FATAL_ERROR "${CLI} loads ${hits} at start")
  endif()
endforeach()
string(REGEX MATCHALL "=>" libs "${out}")
list(LENGTH libs n)
message(STATUS "${CLI} loads ${n} shared libraries, none of: ${FORBIDDEN}")
