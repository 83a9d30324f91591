// The names in a PetscFunctionList (the solver and case registries), sorted, for help texts
// and errors.
#pragma once

#include "solvers/petsc_compat.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace delassus {

inline std::vector<std::string> FunctionListNames(PetscFunctionList list) {
  const char **names = nullptr;
  int n = 0;
  std::vector<std::string> out;
  if (PetscFunctionListGet(list, &names, &n)) return out;
  for (int k = 0; k < n; k++) // PETSc 3.18 counts the terminating NULL in n
    if (names[k]) out.emplace_back(names[k]);
  (void)PetscFree(names);
  std::sort(out.begin(), out.end());
  return out;
}

inline std::string FunctionListText(PetscFunctionList list) {
  std::string text;
  for (const std::string &name : FunctionListNames(list)) text += (text.empty() ? "" : " ") + name;
  return text;
}

} // namespace delassus
