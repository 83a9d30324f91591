# The solver matrix: one test per row of expected.csv (format at the top of that file), each
# running delassus-fc and the independent residual check check_solution.py; plus a check that
# the table covers every registered solver x every FCLIB problem.
set(FC_MATRIX_TABLE ${CMAKE_CURRENT_SOURCE_DIR}/expected.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FC_MATRIX_TABLE})
set(FC_CHECK ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_solution.py --delassus-fc $<TARGET_FILE:delassus-fc>)

# Real shear steps of the tiny split-bottom cell, kept beside this file (not in
# ${DELASSUS_FCLIB_DIR}; expected.csv says how they were dumped and why they are kept).
set(FC_SHEAR_SET_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shear-steps)
set(FC_SHEAR_SET_NAMES sb-tiny-shear-1 sb-tiny-shear-2)
string(REPLACE ";" "," FC_SHEAR_SET_CSV "${FC_SHEAR_SET_NAMES}")
file(STRINGS ${FC_MATRIX_TABLE} fc_matrix_lines)
set(fc_matrix_names "")
foreach(line IN LISTS fc_matrix_lines)
  if(line MATCHES "^[ \t]*(#.*)?$" OR line MATCHES "^solver,")
    continue()
  endif()
  if(NOT line MATCHES "^([^,]*),([^,]*),([^,]*),([^,]*),([^,]*),([^,]*),?(.*)$")
    message(FATAL_ERROR "tests/solvers/expected.csv: malformed row '${line}' (solver,problem,ranks,rtol,max_it,expect,options)")
  endif()
  set(f_solver "${CMAKE_MATCH_1}")
  set(f_problem "${CMAKE_MATCH_2}")
  set(f_ranks "${CMAKE_MATCH_3}")
  set(f_rtol "${CMAKE_MATCH_4}")
  set(f_max_it "${CMAKE_MATCH_5}")
  set(f_expect "${CMAKE_MATCH_6}")
  set(f_options "${CMAKE_MATCH_7}")
  foreach(v f_solver f_problem f_ranks f_rtol f_max_it f_expect f_options)
    string(STRIP "${${v}}" ${v})
  endforeach()
  set(name fc-matrix.${f_solver}.${f_problem})
  set(label matrix)
  if(f_ranks GREATER 1)
    string(APPEND name .np${f_ranks})
    set(label mpi)
  endif()
  if(name IN_LIST fc_matrix_names)
    set(k 2)
    while("${name}.v${k}" IN_LIST fc_matrix_names)
      math(EXPR k "${k} + 1")
    endwhile()
    string(APPEND name .v${k})
  endif()
  list(APPEND fc_matrix_names ${name})
  set(f_path ${DELASSUS_FCLIB_DIR}/${f_problem}.hdf5)
  if(f_problem IN_LIST FC_SHEAR_SET_NAMES)
    set(f_path ${FC_SHEAR_SET_DIR}/${f_problem}.hdf5)
  endif()
  delassus_test(NAME ${name}
                COMMAND ${FC_CHECK} --problem ${f_path} --solver ${f_solver}
                        --ranks ${f_ranks} --mpiexec ${MPIEXEC_EXECUTABLE} --rtol ${f_rtol} --max-it ${f_max_it}
                        --expect ${f_expect} "--options=${f_options}" --out ${CMAKE_CURRENT_BINARY_DIR}/matrix
                LABELS ${label} PROCESSORS ${f_ranks} TIMEOUT 240)
endforeach()

delassus_test(NAME fc-python-residual
              COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fc_fclib.py
              LABELS unit TIMEOUT 60)
delassus_test(NAME fc-matrix-coverage
              COMMAND ${FC_CHECK} --coverage --table ${FC_MATRIX_TABLE} --fclib-dir ${DELASSUS_FCLIB_DIR}
                      --generated ${FC_SHEAR_SET_CSV}
              LABELS matrix TIMEOUT 60)

# Under mpiexec -n 2 (besides the ranks = 2 rows of the table): the FCLIB load distributes W so
# that one r has the same residual on 1 and 2 ranks; solvers whose iterates do not depend on the
# partition give the same r after a fixed number of iterations. Add a solver to the list when
# that holds for it (not for nsgs' hybrid sweep or a Newton with a parallel LU).
set(FC_MPI_PROBLEMS ${DELASSUS_FCLIB_DIR}/KaplasTower-i1061-4.hdf5 ${DELASSUS_FCLIB_DIR}/GranularFCC-6x6x6-s1.hdf5)
set(FC_RANK_INVARIANT_SOLVERS pjacobi apgd)
set(FC_MPI ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_mpi.py)
delassus_test(NAME fc-mpi.load-residual
              COMMAND ${FC_MPI} load ${FC_MPI_PROBLEMS} --delassus-fc $<TARGET_FILE:delassus-fc>
                      --mpiexec ${MPIEXEC_EXECUTABLE} --out ${CMAKE_CURRENT_BINARY_DIR}/mpi
              LABELS mpi PROCESSORS 2 TIMEOUT 240)
foreach(s IN LISTS FC_RANK_INVARIANT_SOLVERS)
  delassus_test(NAME fc-mpi.invariant.${s}
                COMMAND ${FC_MPI} invariant --solver ${s} --iterations 50 ${FC_MPI_PROBLEMS}
                        --delassus-fc $<TARGET_FILE:delassus-fc> --mpiexec ${MPIEXEC_EXECUTABLE}
                        --out ${CMAKE_CURRENT_BINARY_DIR}/mpi
                LABELS mpi PROCESSORS 2 TIMEOUT 240)
endforeach()
