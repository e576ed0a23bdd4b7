# Run at build time (app/CMakeLists.txt): writes OUT, the header that names this binary,
# "rbcflow <project version> (<git describe of the source tree>)", and only when that text changed,
# so that an unchanged tree rebuilds nothing. A tree without git says "unknown commit".
execute_process(COMMAND git -C "${SRC}" describe --always --dirty --abbrev=10
                OUTPUT_VARIABLE rev OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR rev STREQUAL "")
  set(rev "unknown commit")
endif()
set(text "#pragma once\n#define RBCFLOW_VERSION \"rbcflow ${VERSION} (${rev})\"\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
