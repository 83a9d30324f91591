delassus_gtest(test_core test_assembly.cpp test_lowrank.cpp test_anderson.cpp test_sweep_order.cpp)
target_compile_definitions(test_core PRIVATE DELASSUS_FCLIB_DIR_DEFAULT="${DELASSUS_FCLIB_DIR}")
