// The core tests' solve: a registered solver from r = 0 on a problem, with options of its own.
#pragma once

#include "solvers/fc.hpp"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace delassus::coretest {

struct Solved {
  Vec r = nullptr, u = nullptr;
  FCResult res;
  Solved() = default;
  Solved(const Solved &) = delete;
  Solved &operator=(const Solved &) = delete;
  ~Solved() { VecDestroy(&r), VecDestroy(&u); }
};

using SolverOptions = std::vector<std::pair<std::string, std::string>>;

// Solver `type` under options prefix `prefix` (opts: names without the prefix, values; set for
// this solver only), tolerances rtol/atol, at most max_it iterations, from r = 0.
inline PetscErrorCode SolveCold(const FCProblem &p, const std::string &type, const std::string &prefix, double rtol,
                                double atol, PetscInt max_it, Solved *out, const SolverOptions &opts = {}) {
  std::unique_ptr<FCSolver> s;
  PetscFunctionBeginUser;
  for (const auto &[k, v] : opts) PetscCall(PetscOptionsSetValue(nullptr, ("-" + prefix + k).c_str(), v.c_str()));
  PetscCall(FCSolverCreate(PETSC_COMM_SELF, type.c_str(), &s));
  PetscCall(s->setFromOptions(prefix.c_str()));
  for (const auto &kv : opts) PetscCall(PetscOptionsClearValue(nullptr, ("-" + prefix + kv.first).c_str()));
  s->setTolerances(rtol, atol, max_it);
  s->setWarmStart(false);
  PetscCall(MatCreateVecs(FCProblemSparse(p), &out->r, &out->u));
  PetscCall(s->solve(p, out->r, out->u, &out->res));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace delassus::coretest
