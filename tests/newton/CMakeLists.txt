# The semismooth Newton solvers (newton_ac, newton_fb), their per-contact functions and the
# fallback chain. The problems built by hand come from tests/solvers_unit/test_problems.
delassus_gtest(newton_unit test_ncp_functions.cpp test_newton.cpp
               ${CMAKE_SOURCE_DIR}/tests/solvers_unit/test_problems.cpp)
target_include_directories(newton_unit PRIVATE ${CMAKE_SOURCE_DIR}/tests/solvers_unit)
delassus_test(NAME newton_unit_mpi2
              COMMAND mpiexec -n 2 $<TARGET_FILE:newton_unit> --gtest_filter=NewtonSolvers.*
              LABELS mpi PROCESSORS 2 TIMEOUT 300)
