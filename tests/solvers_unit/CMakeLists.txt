# Unit tests of the solver pieces (cone projection, local 3x3 solvers, nsgs kernels) and of nsgs / pjacobi /
# apgd on small problems built by hand. The same executable runs again under mpiexec -n 2.
delassus_gtest(solvers_unit test_cone.cpp test_local.cpp test_solvers.cpp test_problems.cpp test_nsgs_kernels.cpp)
delassus_test(NAME solvers_unit_mpi2
              COMMAND mpiexec -n 2 $<TARGET_FILE:solvers_unit> --gtest_filter=Solvers.*:SolversMultiRank.*
              LABELS mpi PROCESSORS 2 TIMEOUT 300)
