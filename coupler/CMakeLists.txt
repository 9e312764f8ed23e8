# The coupler, one folder and one library per concept (each may be tested alone):
#   acceleration/  partita_acceleration   constant, Aitken, IQN-ILS, IQN-IMVJ
#   transport/     partita_transport      ZeroMQ hub the participants connect to
#   mapping/       partita_mapping        data mapping between non-matching interface points
#   convergence/ predictor/ scheme/ output/ config/  partita_coupler_core
# partita-coupler (app/) is the process the launcher starts.
#
# Headers are included as "coupler/<concept>/<file>.hpp". The include folder given to users of
# these libraries holds `coupler` alone (a link to this folder in the build tree), not the
# repository root, so nothing outside coupler/ becomes includable through them. The coupler's
# libraries are internal: they are not installed (the participant library is, interfaces/).
set(PARTITA_COUPLER_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${PARTITA_COUPLER_INCLUDE})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${PARTITA_COUPLER_INCLUDE}/coupler SYMBOLIC)
function(partita_coupler_lib name)
  set(srcs)
  foreach(d ${ARGN})
    file(GLOB s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/*.cpp)
    list(APPEND srcs ${s})
  endforeach()
  if(NOT srcs)  # a concept whose sources are not written yet still gives a linkable target
    set(srcs ${CMAKE_CURRENT_BINARY_DIR}/${name}_empty.cpp)
    file(WRITE ${srcs} "// no sources yet\n")
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PARTITA_COUPLER_INCLUDE}>)
  target_link_libraries(${name} PUBLIC partita_common partita_eigen PRIVATE partita_warnings)
endfunction()

partita_coupler_lib(partita_acceleration acceleration)
partita_coupler_lib(partita_transport transport)
target_link_libraries(partita_transport PUBLIC partita_interfaces PRIVATE partita_zmq)
partita_coupler_lib(partita_mapping mapping)
partita_coupler_lib(partita_coupler_core convergence predictor scheme output config)
target_link_libraries(partita_coupler_core PUBLIC partita_acceleration partita_transport
  partita_mapping
  PRIVATE partita_hdf5)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
  add_executable(partita-coupler app/main.cpp)
  target_link_libraries(partita-coupler PRIVATE partita_coupler_core partita_json partita_warnings)
  install(TARGETS partita-coupler COMPONENT programs)
endif()
