#include "io/provenance.hpp"

#include "io/h5util.hpp"

#include <cstdio>
#include <cstdlib>

namespace delassus {

namespace {

PetscErrorCode WriteAttrString(hid_t loc, const char *name, const std::string &s) {
  PetscFunctionBeginUser;
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<size_t>(1, s.size()));
  const hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists(loc, name) > 0) H5Adelete(loc, name);
  const hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(a >= 0 && H5Awrite(a, type, s.empty() ? "" : s.c_str()) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "HDF5: cannot write attribute %s", name);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// What -fc_view prints, as text: an ASCII viewer on a memory stream (the solvers' view()
// prints through PetscViewerASCIIPrintf, which a string viewer refuses).
PetscErrorCode ViewText(const FCSolver &solver, std::string *text) {
  char *buf = nullptr;
  size_t len = 0;
  PetscViewer v;
  PetscFunctionBeginUser;
  FILE *fp = open_memstream(&buf, &len);
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_MEM, "open_memstream failed for the solver's view");
  PetscCall(PetscViewerCreate(PETSC_COMM_SELF, &v));
  PetscCall(PetscViewerSetType(v, PETSCVIEWERASCII));
  PetscCall(PetscViewerASCIISetFILE(v, fp));
  PetscCall(solver.view(v));
  PetscCall(PetscViewerDestroy(&v));
  std::fclose(fp);
  *text = std::string(buf, len);
  std::free(buf);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WriteBuild(hid_t g, const BuildInfo &build) {
  char petsc[128];
  unsigned maj, min, rel;
  PetscFunctionBeginUser;
  PetscCall(PetscGetVersion(petsc, sizeof(petsc)));
  H5get_libversion(&maj, &min, &rel);
  PetscCall(WriteAttrString(g, "git_commit", build.commit));
  PetscCall(WriteAttrString(g, "build_type", build.build_type));
  PetscCall(WriteAttrString(g, "petsc_version", petsc));
  PetscCall(WriteAttrString(g, "hdf5_version", std::to_string(maj) + "." + std::to_string(min) + "." +
                                                   std::to_string(rel)));
  char *all;
  PetscCall(PetscOptionsGetAll(nullptr, &all));
  PetscCall(WriteAttrString(g, "options", all));
  PetscCall(PetscFree(all));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

PetscErrorCode Provenance::begin(hid_t file, const BuildInfo &build) {
  hid_t top, g;
  PetscFunctionBeginUser;
  file_ = file;
  PetscCall(H5WriteAttrInt(file, "schema_version", RunFileSchemaVersion));
  PetscCall(H5RequireGroup(file, "provenance", &top));
  int k = 0;
  while (H5Lexists(top, ("run_" + std::to_string(k)).c_str(), H5P_DEFAULT) > 0) k++;
  run_ = "provenance/run_" + std::to_string(k);
  PetscCall(H5CreateGroup(file, run_.c_str(), &g));
  PetscCall(WriteBuild(g, build));
  H5Gclose(g);
  H5Gclose(top);
  key_.clear();
  stages_ = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode Provenance::observe(PetscInt step, double t, const std::string &stage, double dt,
                                   const FCSolver &solver) {
  char key[512];
  PetscFunctionBeginUser;
  if (file_ < 0) PetscFunctionReturn(PETSC_SUCCESS);
  (void)std::snprintf(key, sizeof(key), "%s|%.17g|%s|%.17g|%.17g|%" PetscInt_FMT, stage.c_str(), dt,
                      solver.type().c_str(), (double)solver.rtol(), (double)solver.atol(), solver.maxIt());
  if (key_ == key) PetscFunctionReturn(PETSC_SUCCESS);
  key_ = key;
  hid_t g;
  PetscCall(H5CreateGroup(file_, (run_ + "/stage_" + std::to_string(stages_++)).c_str(), &g));
  std::string view;
  PetscCall(ViewText(solver, &view));
  PetscCall(H5WriteAttrInt(g, "step", step));
  PetscCall(H5WriteAttrDouble(g, "t", t));
  PetscCall(WriteAttrString(g, "stage", stage.empty() ? "run" : stage));
  PetscCall(H5WriteAttrDouble(g, "dt", dt));
  PetscCall(WriteAttrString(g, "fc_type", solver.type()));
  PetscCall(H5WriteAttrDouble(g, "fc_rtol", solver.rtol()));
  PetscCall(H5WriteAttrDouble(g, "fc_atol", solver.atol()));
  PetscCall(H5WriteAttrInt(g, "fc_max_it", solver.maxIt()));
  PetscCall(WriteAttrString(g, "fc_view", view));
  H5Gclose(g);
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus
