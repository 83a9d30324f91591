// PETSc says what was wrong with an option's value but not which option it was ("Input string
// abc has no numeric value"): the programs name it, with its case file and line.
#pragma once

#include <string>

namespace delassus {

// msg rewritten to name the option(s) whose value PETSc could not parse, or msg unchanged.
// Reads the options database: call before PetscFinalize.
std::string ExplainOptionError(const std::string &msg);

} // namespace delassus
