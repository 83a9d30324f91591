cmake_minimum_required(VERSION 3.20)
project(delassus LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DELASSUS_WERROR "Treat warnings as errors" OFF)
option(DELASSUS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra)
if(DELASSUS_WERROR)
  add_compile_options(-Werror)
endif()
if(DELASSUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc>=3.18)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
find_package(Eigen3 3.4 REQUIRED CONFIG)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "delassus needs the parallel (Open MPI) HDF5 build: install libhdf5-openmpi-dev")
endif()
find_package(fclib CONFIG REQUIRED)

# The frictional-contact solver layer: no particle code, usable on its own (delassus-fc).
file(GLOB DELASSUS_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/solvers/*.cpp)
list(FILTER DELASSUS_SOLVER_SOURCES EXCLUDE REGEX ".*/solvers/fclib_raw\\.cpp$")
# libfclib (and the serial HDF5 it is built on) is seen by solvers/fclib_raw.cpp alone: its own
# target, so the serial HDF5 headers never reach a file that uses PETSc's (Open MPI) HDF5.
add_library(delassus_fclib STATIC ${CMAKE_SOURCE_DIR}/solvers/fclib_raw.cpp)
target_link_libraries(delassus_fclib PRIVATE FCLIB::fclib)
add_library(delassus_fc ${DELASSUS_SOLVER_SOURCES})
target_include_directories(delassus_fc PUBLIC ${CMAKE_SOURCE_DIR}/solvers ${CMAKE_SOURCE_DIR}/src)
target_include_directories(delassus_fc PRIVATE ${HDF5_INCLUDE_DIRS}) # petscviewerhdf5.h (fclib_io.cpp)
target_link_libraries(delassus_fc PUBLIC PkgConfig::PETSC MPI::MPI_CXX Eigen3::Eigen)
target_link_libraries(delassus_fc PRIVATE delassus_fclib)

# The simulator: particles, detection, assembly, time step, cases, output.
file(GLOB DELASSUS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER DELASSUS_SIM_SOURCES EXCLUDE REGEX ".*/src/main_[a-z_]*\\.cpp$")
add_library(delassus_sim ${DELASSUS_SIM_SOURCES})
target_include_directories(delassus_sim PUBLIC ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_definitions(delassus_sim PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(delassus_sim PUBLIC delassus_fc ${HDF5_C_LIBRARIES} PkgConfig::YAML)

add_executable(delassus src/main_delassus.cpp)
target_link_libraries(delassus PRIVATE delassus_sim)

if(EXISTS ${CMAKE_SOURCE_DIR}/src/main_delassus_fc.cpp)
  add_executable(delassus-fc src/main_delassus_fc.cpp)
  target_link_libraries(delassus-fc PRIVATE delassus_sim)
endif()

if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
