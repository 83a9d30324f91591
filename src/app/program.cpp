#include "app/program.hpp"

#include "app/case_file.hpp"

#include <cstdio>
#include <cstring>
#include <string>

namespace delassus {

PetscErrorCode CheckOptionsUsed() {
  PetscInt n;
  char **names, **values;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::string list;
  for (PetscInt k = 0; k < n; k++) {
    const std::string nm = names[k];
    // Read by PETSc itself at finalize or by the options-file machinery.
    if (nm == "options_left" || nm == "log_view" || nm.rfind("options_file", 0) == 0 || nm == "malloc_dump" ||
        nm == "malloc_debug")
      continue;
    const std::string where = CaseFileWhere(nm);
    list += " -" + nm + (values[k] ? std::string(" ") + values[k] : std::string()) +
            (where.empty() ? std::string() : " (" + where + ")");
  }
  PetscCall(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  PetscCheck(list.empty(), PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG,
             "unused option(s):%s (misspelled, or not read by -case_type/-fc_type in use; -help lists them)",
             list.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

int RunProgram(int argc, char **argv, const char *help, PetscErrorCode (*body)()) {
  const char *prog = std::strrchr(argv[0], '/') ? std::strrchr(argv[0], '/') + 1 : argv[0];
  // PETSc's YAML loader says neither where nor why a case file is wrong: check it first.
  for (int k = 1; k + 1 < argc; k++)
    if (!std::strcmp(argv[k], "-options_file_yaml")) {
      CaseFileInfo info;
      if (const std::string e = CaseFileCheck(argv[k + 1], &info); !e.empty()) {
        std::fprintf(stderr, "%s: error: %s\n", prog, e.c_str());
        return 1;
      }
    }
  if (PetscInitialize(&argc, &argv, nullptr, help)) return 1;
  PetscBool traceback = PETSC_FALSE;
  (void)PetscOptionsGetBool(nullptr, nullptr, "-delassus_traceback", &traceback, nullptr);
  if (!traceback) (void)PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr = body();
  if (ierr) {
    const char *text = nullptr;
    char *specific = nullptr;
    (void)PetscErrorMessage(ierr, &text, &specific);
    std::fprintf(stderr, "%s: error: %s\n", prog, specific && specific[0] ? specific : (text ? text : "unknown error"));
    std::fflush(stderr);
  }
  if (!traceback) (void)PetscPopErrorHandler();
  (void)PetscFinalize();
  return ierr ? 1 : 0;
}

} // namespace delassus
