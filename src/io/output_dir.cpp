#include "io/output_dir.hpp"

#include "io/checkpoint.hpp"

#include <filesystem>
#include <vector>

namespace delassus {

PetscErrorCode OutputOverwriteFromOptions(bool *overwrite) {
  PetscBool o = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, "output_", "Output directory", "Output");
  PetscCall(PetscOptionsBool("-overwrite", "Replace another run's files in -output_dir (run file, XDMF, checkpoint slots)",
                             "Output", o, &o, nullptr));
  PetscOptionsEnd();
  *overwrite = o;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OutputDirClaim(const Output &out, const std::string &checkpoint_dir, bool overwrite) {
  PetscFunctionBeginUser;
  const std::string xdmf = out.path().substr(0, out.path().size() - 3) + ".xdmf";
  std::vector<std::string> candidates = {out.path(), out.path() + ".part", xdmf};
  for (int s = 0; s < 2; s++)
    for (const char *tail : {"", ".tmp"}) candidates.push_back(CheckpointSlotPath(checkpoint_dir, s) + tail);
  std::vector<std::string> found;
  std::error_code ec;
  for (const std::string &p : candidates)
    if (std::filesystem::exists(p, ec)) found.push_back(p);
  if (found.empty()) PetscFunctionReturn(PETSC_SUCCESS);
  std::string list;
  for (const std::string &p : found) list += (list.empty() ? "" : ", ") + std::filesystem::path(p).lexically_relative(out.dir()).string();
  PetscCheck(overwrite, PETSC_COMM_WORLD, PETSC_ERR_FILE_OPEN,
             "output directory %s holds another run's files (%s): give -output_overwrite to replace them, "
             "-checkpoint_restart to continue that run, or another -output_dir",
             out.dir().c_str(), list.c_str());
  for (const std::string &p : found) {
    std::filesystem::remove(p, ec);
    PetscCheck(!ec, PETSC_COMM_WORLD, PETSC_ERR_FILE_WRITE, "-output_overwrite: cannot remove %s: %s", p.c_str(),
               ec.message().c_str());
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
