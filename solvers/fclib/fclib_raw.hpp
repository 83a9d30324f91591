// The libfclib boundary: plain C++ data in, plain C++ data out. Only fclib_raw.cpp includes
// fclib.h (libfclib is built on Debian's serial HDF5, the rest of delassus on the Open MPI
// one), and no HDF5 handle or libfclib struct leaves it. Serial: call from one rank.
#pragma once

#include <string>
#include <vector>

namespace delassus::fclib_raw {

// A 3D FCLIB local problem, u = W r + q, with W (n x n, n = 3 nc) as compressed rows.
struct Local {
  int n = 0;
  std::vector<int> rowptr, col; // n + 1 row pointers, column indices
  std::vector<double> val;
  std::vector<double> q, mu; // n and n / 3 entries
  std::string title, description;
};

struct Solution {
  std::vector<double> r, u; // n entries each
};

// Each returns "" on success, else what went wrong. The file must have passed
// FCLIBCheckFile (fclib_io.cpp) first: libfclib exit()s on malformed files.
std::string ReadLocal(const char *path, Local *p);
// Writes a new file (path must not exist) with the problem, then /solution and the first
// /guesses entry when given.
std::string WriteLocal(const char *path, const Local &p, const Solution *solution,
                       const Solution *guess);
// Reads /solution (guess = false) or /guesses/1 (guess = true); n = rows of W.
std::string ReadSolution(const char *path, bool guess, int n, Solution *s);

} // namespace delassus::fclib_raw
