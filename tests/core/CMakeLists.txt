delassus_gtest(test_core test_assembly.cpp test_lowrank.cpp)
