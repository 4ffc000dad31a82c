# Run at build time (cmake -DSOURCE_DIR=... -DOUTPUT=... -P stamp_commit.cmake): writes the commit the
# binary is built from into OUTPUT, touching it only when it changed, so a build without new commits
# recompiles nothing.
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD OUTPUT_VARIABLE _head
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0 OR _head STREQUAL "")
  set(_commit "unknown")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE _dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_dirty STREQUAL "")
    set(_commit "${_head}")
  else()
    set(_commit "${_head}-dirty")
  endif()
endif()
set(_text "#pragma once\n#define BAPBENCH_GIT_COMMIT \"${_commit}\"\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" _old)
endif()
if(NOT _old STREQUAL _text)
  file(WRITE "${OUTPUT}" "${_text}")
endif()
