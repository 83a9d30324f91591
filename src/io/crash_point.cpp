#include "io/crash_point.hpp"

#include <csignal>

namespace delassus {

namespace {
CrashAt crash_where = CrashAt::none;
PetscInt crash_step = -1;
} // namespace

void CrashPointSet(CrashAt where, PetscInt step) {
  crash_where = where;
  crash_step = step;
}

void CrashPoint(CrashAt where, PetscInt step) {
  if (where == crash_where && (where == CrashAt::close || step == crash_step)) std::raise(SIGKILL);
}

} // namespace delassus
