// FCLIB (the HDF5 format of Siconos and LMGC90) in and out for FCProblem.
//
// A local 3D problem: W (stored as compressed rows, u = W r + q), q, mu per contact, and
// optionally /solution {r, u} and /guesses. Read into W as BAIJ (bs 3) with exact
// preallocation, distributed by contact rows over comm; written from rank 0.
#pragma once

#include "solvers/fc.hpp"

#include <string>

namespace delassus {

// Reads an FCLIB local problem. Rank 0 reads the file and broadcasts it (these files are
// small; a broadcast is simpler than a row-range scatter and gives one collective error),
// each rank keeps its contact rows (PETSC_DECIDE). p->name is the file's base name without
// extension. Errors name the file and the cause: missing, not HDF5, not a local 3D
// problem, sizes not a multiple of 3.
PetscErrorCode FCProblemLoadFCLIB(MPI_Comm comm, const char *path, FCProblem *p);

// Writes p (gathered to rank 0) as a new FCLIB local file at path (an existing file is
// replaced), with /solution {r, u} when r_solution is given (u computed as W r + q when
// u_solution is nullptr) and /guesses/1 {r, W r + q} when r_guess is given. Collective.
PetscErrorCode FCProblemWriteFCLIB(const FCProblem &p, const char *path, Vec r_solution,
                                   Vec u_solution, Vec r_guess);

enum class FCLIBSolutionKind { solution, guess };
// Reads /solution (or /guesses/1) of an FCLIB file into r (and u when not nullptr), laid
// out like p.q. Collective.
PetscErrorCode FCSolutionLoadFCLIB(const FCProblem &p, const char *path, FCLIBSolutionKind which,
                                   Vec r, Vec u);

// Checks, without libfclib (which exit()s on malformed files), that path is a readable
// FCLIB local 3D problem (and holds /solution or /guesses when asked). *err is empty when
// it is, else the reason; *rows (when not nullptr) is then the number of rows of W.
// Not collective (PETSC_COMM_SELF).
PetscErrorCode FCLIBCheckFile(const char *path, bool need_solution, bool need_guess, PetscInt *rows,
                              std::string *err);

} // namespace delassus
