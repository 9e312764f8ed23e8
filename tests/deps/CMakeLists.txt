# One smoke test per declared dependency: each proves the library is found, links, and does the
# job we use it for, so a broken install fails here with a plain name rather than deep inside.
partita_add_gtest(test_dep_eigen SOURCES eigen.cpp LIBS partita_eigen)
partita_add_gtest(test_dep_sundials SOURCES sundials.cpp LIBS partita_sundials)
partita_add_gtest(test_dep_suitesparse SOURCES suitesparse.cpp LIBS partita_suitesparse partita_eigen)
partita_add_gtest(test_dep_zeromq SOURCES zeromq.cpp LIBS partita_zmq)
partita_add_gtest(test_dep_hdf5 SOURCES hdf5.cpp LIBS partita_hdf5)
partita_add_gtest(test_dep_gmsh SOURCES gmsh.cpp LIBS partita_gmsh)
partita_add_gtest(test_dep_json SOURCES json.cpp LIBS partita_json)
