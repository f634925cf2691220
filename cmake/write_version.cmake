# Run at every build (the slambot_version target): writes OUT with
#   #define SLAMBOT_VERSION "<project version>+<commit>[.dirty][.native]"
# only when the text changes, so a new commit (or uncommitted changes to tracked files)
# shows in the outputs' version without reconfiguring, and nothing recompiles otherwise.
# Inputs: SRC (source dir), OUT (file to write), PROJECT_VERSION, NATIVE (SLAMBOT_NATIVE).
set(version "${PROJECT_VERSION}")
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY "${SRC}"
  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(rc EQUAL 0 AND commit)
  set(version "${version}+${commit}")
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY "${SRC}"
    OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(changes)
    set(version "${version}.dirty")
  endif()
endif()
if(NATIVE)
  set(version "${version}.native")  # a -march=native binary (SLAMBOT_NATIVE)
endif()
set(text "#define SLAMBOT_VERSION \"${version}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
else()
  set(old "")
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
