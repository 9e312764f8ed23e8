# cmake/PartitaRevision.cmake in its three cases: a source folder outside any git repository
# gives "unknown", a given REVISION wins, and this source tree (when git is installed) gives its
# `git describe` (12 hex digits, maybe "-dirty"). Fails with a message naming the case.
#   cmake -DSOURCE=<repository> -DWORK=<scratch folder> -P revision_without_git.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/not_a_repository)
set(ENV{GIT_CEILING_DIRECTORIES} ${WORK})  # git must not find a repository above the folder

function(revision_of source revision out)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${source}
    -DTEMPLATE=${SOURCE}/common/src/version.cpp.in -DOUTPUT=${WORK}/version.cpp -DVERSION=1.2.3
    -DREVISION=${revision} -P ${SOURCE}/cmake/PartitaRevision.cmake RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "PartitaRevision.cmake failed (${rc}) for ${source}")
  endif()
  file(READ ${WORK}/version.cpp text)
  if(NOT text MATCHES "version\\(\\) { return \"1\\.2\\.3\"; }")
    message(FATAL_ERROR "no version 1.2.3 in:\n${text}")
  endif()
  string(REGEX MATCH "revision\\(\\) { return \"([^\"]*)\"; }" found "${text}")
  set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()

revision_of(${WORK}/not_a_repository "" r)
if(NOT r STREQUAL "unknown")
  message(FATAL_ERROR "outside git the revision is `${r}`, expected `unknown`")
endif()
revision_of(${WORK}/not_a_repository "v1.2.3-tarball" r)
if(NOT r STREQUAL "v1.2.3-tarball")
  message(FATAL_ERROR "with REVISION=v1.2.3-tarball the revision is `${r}`")
endif()
find_program(GIT git)
if(GIT AND EXISTS ${SOURCE}/.git)
  revision_of(${SOURCE} "" r)
  if(NOT r MATCHES "[0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f](-dirty)?$")
    message(FATAL_ERROR "in the source tree the revision is `${r}`, expected git describe's")
  endif()
  message(STATUS "source tree revision: ${r}")
endif()
message(STATUS "PASS")
