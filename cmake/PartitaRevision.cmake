# Writes OUTPUT (partita_version.cpp) from TEMPLATE with the release VERSION and the git revision
# of SOURCE_DIR (`git describe --always --dirty`), or REVISION when given (a packager's tarball
# build), or "unknown" when neither git nor a repository is there. Run with `cmake -P` before
# every build of partita_common, so the revision follows commits without a re-configure; the file
# is rewritten only when its text changes, so an unchanged revision recompiles nothing.
#   cmake -DSOURCE_DIR=... -DTEMPLATE=... -DOUTPUT=... -DVERSION=... [-DREVISION=...] -P this
set(PARTITA_VERSION "${VERSION}")
set(PARTITA_REVISION "${REVISION}")
if(PARTITA_REVISION STREQUAL "")
  set(PARTITA_REVISION "unknown")
  find_program(PARTITA_GIT git)
  if(PARTITA_GIT)
    execute_process(COMMAND ${PARTITA_GIT} -C ${SOURCE_DIR} describe --always --dirty --abbrev=12
                    OUTPUT_VARIABLE rev OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE rc ERROR_QUIET)
    if(rc EQUAL 0 AND NOT rev STREQUAL "")
      set(PARTITA_REVISION "${rev}")
    endif()
  endif()
endif()
configure_file(${TEMPLATE} ${OUTPUT} @ONLY)
