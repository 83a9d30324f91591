#include "app/option_errors.hpp"

#include "app/case_file.hpp"

#include "solvers/petsc_compat.hpp"

#include <cctype>
#include <regex>
#include <sstream>
#include <vector>

namespace delassus {

namespace {

// The options whose value contains bad (a list option fails on one of its entries).
std::vector<std::string> OptionsWithValue(const std::string &bad) {
  std::vector<std::string> found;
  char *all = nullptr;
  if (PetscOptionsGetAll(nullptr, &all) || !all) return found;
  std::istringstream in(all);
  (void)PetscFree(all);
  std::string tok, name;
  while (in >> tok) {
    if (tok.size() > 1 && tok[0] == '-' && !std::isdigit((unsigned char)tok[1]) && tok[1] != '.') {
      name = tok;
      continue;
    }
    std::stringstream entries(tok);
    for (std::string e; std::getline(entries, e, ',');)
      if (e == bad && !name.empty()) {
        found.push_back(name + " " + tok);
        break;
      }
  }
  return found;
}

} // namespace

std::string ExplainOptionError(const std::string &msg) {
  static const std::pair<std::regex, const char *> kinds[] = {
      {std::regex("^Input string (.*) has no numeric value"), "a number"},
      {std::regex("^Input string (.*) has no integer value"), "an integer"},
      {std::regex("^Unknown logical value: (.*)$"), "true or false"},
  };
  for (const auto &[re, expected] : kinds) {
    std::smatch m;
    if (!std::regex_search(msg, m, re)) continue;
    const std::vector<std::string> opts = OptionsWithValue(m[1].str());
    if (opts.empty()) return msg;
    std::string out;
    for (const std::string &o : opts) {
      const std::string where = CaseFileWhere(o.substr(1, o.find(' ') - 1));
      out += (out.empty() ? "option " : " or ") + o + (where.empty() ? "" : " (" + where + ")");
    }
    return out + ": '" + m[1].str() + "' is not " + expected;
  }
  return msg;
}

} // namespace delassus
