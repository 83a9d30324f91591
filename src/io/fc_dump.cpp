#include "io/fc_dump.hpp"

#include "solvers/fclib/fclib_io.hpp"

#include <algorithm>
#include <filesystem>

namespace delassus {

FCDump::~FCDump() { (void)VecDestroy(&guess_); }

PetscErrorCode FCDump::setFromOptions(const std::string &output_dir) {
  PetscInt steps[1024] = {0}, n = 1024;
  PetscBool set;
  char dir[PETSC_MAX_PATH_LEN];
  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(dir, output_dir.c_str(), sizeof(dir)));
  PetscOptionsBegin(PETSC_COMM_WORLD, "fc_", "Dumping time steps as FCLIB files", "FCDump");
  PetscCall(PetscOptionsIntArray("-dump_steps", "Steps to dump (comma list)", "FCDump", steps, &n, &set));
  PetscCall(PetscOptionsInt("-dump_every", "Dump every k-th step (0: none)", "FCDump", every_, &every_, nullptr));
  PetscCall(PetscOptionsString("-dump_dir", "Directory of the step_<n>.hdf5 files", "FCDump", dir, dir, sizeof(dir),
                               nullptr));
  PetscOptionsEnd();
  PetscCheck(every_ >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-fc_dump_every must be >= 0, got %" PetscInt_FMT,
             every_);
  steps_.assign(steps, steps + (set ? n : 0));
  for (PetscInt s : steps_)
    PetscCheck(s >= 1, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "-fc_dump_steps: steps are counted from 1, got %" PetscInt_FMT, s);
  dir_ = dir;
  PetscFunctionReturn(PETSC_SUCCESS);
}

bool FCDump::wants(PetscInt step) const {
  return (every_ > 0 && step % every_ == 0) || std::find(steps_.begin(), steps_.end(), step) != steps_.end();
}

PetscErrorCode FCDump::beforeSolve(PetscInt step, const FCProblem &, Vec r) {
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&guess_));
  if (!wants(step)) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecDuplicate(r, &guess_));
  PetscCall(VecCopy(r, guess_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FCDump::afterSolve(PetscInt step, const FCProblem &p, Vec r, Vec u, const FCResult &) {
  PetscFunctionBeginUser;
  if (!wants(step)) PetscFunctionReturn(PETSC_SUCCESS);
  if (p.nc == 0) { // FCLIB cannot hold an empty problem
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "fc_dump: step %" PetscInt_FMT " has no contacts: not dumped\n", step));
    PetscCall(VecDestroy(&guess_));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  PetscCheck(!ec, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-fc_dump_dir: cannot create %s: %s", dir_.c_str(),
             ec.message().c_str());
  const std::string path = dir_ + "/step_" + std::to_string(step) + ".hdf5";
  PetscCall(FCProblemWriteFCLIB(p, path.c_str(), r, u, guess_));
  PetscCall(VecDestroy(&guess_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
