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
  # GCC 12's flow analysis under ASan reports std::regex/std::function internals as maybe
  # uninitialized (false positives, GCC bug 105562): with -Werror the sanitizer build would not build.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -Wno-maybe-uninitialized)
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

# Libraries by layer (README "Layout"); each links only the layers below it.
#   solvers (+ fclib)  <-  engine  <-  io  <-  cases  <-  run  <-  apps/delassus
#   solvers, app       <-  fctool  <-  apps/delassus-fc
# Headers are included by their path from the repository (solvers/...) or from src/ (engine/...).
function(delassus_library name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${ARGN})
  add_library(${name} ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
endfunction()

# libfclib (and the serial HDF5 it is built on) is seen by solvers/fclib/fclib_raw.cpp alone: its
# own target, so the serial HDF5 headers never reach a file that uses PETSc's (Open MPI) HDF5.
add_library(delassus_fclib STATIC ${CMAKE_SOURCE_DIR}/solvers/fclib/fclib_raw.cpp)
target_include_directories(delassus_fclib PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(delassus_fclib PRIVATE FCLIB::fclib)

# The frictional-contact solvers: interface, registry, residual, impls/, local/, fclib/.
file(GLOB_RECURSE DELASSUS_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/solvers/*.cpp)
list(FILTER DELASSUS_SOLVER_SOURCES EXCLUDE REGEX ".*/solvers/fclib/fclib_raw\\.cpp$")
add_library(delassus_solvers ${DELASSUS_SOLVER_SOURCES})
target_include_directories(delassus_solvers PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(delassus_solvers PRIVATE ${HDF5_INCLUDE_DIRS}) # fclib_check.cpp reads HDF5 itself
target_compile_definitions(delassus_solvers PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(delassus_solvers PUBLIC PkgConfig::PETSC MPI::MPI_CXX Eigen3::Eigen)
target_link_libraries(delassus_solvers PRIVATE delassus_fclib ${HDF5_C_LIBRARIES})

# The commit and build type (app/build_info.hpp, generated at every build, for the run file's
# provenance and delassus-fc -fc_list_types).
set(DELASSUS_GENERATED ${CMAKE_BINARY_DIR}/generated)
add_custom_target(delassus_build_info
                  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${DELASSUS_GENERATED}/app/build_info.hpp
                          -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
                  BYPRODUCTS ${DELASSUS_GENERATED}/app/build_info.hpp VERBATIM)

# The program frame: PetscInitialize, one-line errors, case files, the unused-option check.
delassus_library(delassus_app ${CMAKE_SOURCE_DIR}/src/app/*.cpp)
add_dependencies(delassus_app delassus_build_info)
target_include_directories(delassus_app PUBLIC ${DELASSUS_GENERATED})
target_link_libraries(delassus_app PUBLIC PkgConfig::PETSC MPI::MPI_CXX PkgConfig::YAML)

# The engine: world, contact detection, assembly of W and q, the time step.
delassus_library(delassus_engine ${CMAKE_SOURCE_DIR}/src/engine/*.cpp)
target_link_libraries(delassus_engine PUBLIC delassus_solvers)

# Files: the run file, checkpoints, FCLIB dumps.
delassus_library(delassus_io ${CMAKE_SOURCE_DIR}/src/io/*.cpp)
target_include_directories(delassus_io PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(delassus_io PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(delassus_io PUBLIC delassus_engine ${HDF5_C_LIBRARIES})

# The cases: spheres, packing, split_bottom/.
delassus_library(delassus_cases ${CMAKE_SOURCE_DIR}/src/cases/*.cpp)
target_link_libraries(delassus_cases PUBLIC delassus_io)

# The simulation driver (time loop, run control, checkpoint control).
delassus_library(delassus_run ${CMAKE_SOURCE_DIR}/src/run/*.cpp)
target_link_libraries(delassus_run PUBLIC delassus_cases delassus_app)

# delassus-fc's body: FCLIB problems solved by any registered solver.
delassus_library(delassus_fctool ${CMAKE_SOURCE_DIR}/src/fctool/*.cpp)
target_link_libraries(delassus_fctool PUBLIC delassus_solvers delassus_app)

add_executable(delassus apps/delassus.cpp)
target_link_libraries(delassus PRIVATE delassus_run)
add_executable(delassus-fc apps/delassus-fc.cpp)
target_link_libraries(delassus-fc PRIVATE delassus_fctool)

if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
