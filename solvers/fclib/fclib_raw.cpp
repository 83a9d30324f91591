// The only translation unit that calls libfclib (see fclib_raw.hpp for why).
#include "solvers/fclib/fclib_raw.hpp"

extern "C" {
#include <fclib.h> // no extern "C" guard of its own
}

#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace delassus::fclib_raw {

namespace {

// libfclib takes char * for strings it only reads.
std::vector<char> CString(const std::string &s) { return std::vector<char>(s.c_str(), s.c_str() + s.size() + 1); }

std::string Str(const char *s) { return s ? std::string(s) : std::string(); }

// Rows of W from libfclib's compressed rows (nz = -2) or compressed columns (nz = -1).
std::string ToRows(const fclib_matrix &W, Local *p) {
  const int n = W.m;
  p->rowptr.assign(n + 1, 0);
  if (W.nz == -2) {
    const int nnz = W.p[n];
    p->rowptr.assign(W.p, W.p + n + 1);
    p->col.assign(W.i, W.i + nnz);
    p->val.assign(W.x, W.x + nnz);
  } else if (W.nz == -1) {
    const int nnz = W.p[W.n];
    for (int k = 0; k < nnz; k++) p->rowptr[W.i[k] + 1]++;
    for (int i = 0; i < n; i++) p->rowptr[i + 1] += p->rowptr[i];
    p->col.resize(nnz);
    p->val.resize(nnz);
    std::vector<int> next(p->rowptr.begin(), p->rowptr.end() - 1);
    for (int j = 0; j < W.n; j++)
      for (int k = W.p[j]; k < W.p[j + 1]; k++) {
        const int at = next[W.i[k]]++;
        p->col[at] = j;
        p->val[at] = W.x[k];
      }
  } else {
    return "W is stored as triplets (nz = " + std::to_string(W.nz) +
           "); only compressed rows (nz = -2) or columns (nz = -1) are read";
  }
  for (int k = 0; k < p->rowptr[n]; k++)
    if (p->col[k] < 0 || p->col[k] >= n) return "W has a column index out of range";
  return "";
}

} // namespace

std::string ReadLocal(const char *path, Local *p) {
  fclib_local *f = fclib_read_local(path);
  if (!f) return "libfclib could not read the local problem";
  std::string err;
  if (f->spacedim != 3) err = "spacedim is " + std::to_string(f->spacedim) + ", not 3";
  else if (!f->W || f->W->m != f->W->n) err = "W is not square";
  else if (f->V || f->R) err = "the problem has V and R (equality constraints): not supported";
  if (err.empty()) err = ToRows(*f->W, p);
  if (err.empty()) {
    p->n = f->W->m;
    p->q.assign(f->q, f->q + p->n);
    p->mu.assign(f->mu, f->mu + p->n / 3);
    if (f->info) {
      p->title = Str(f->info->title);
      p->description = Str(f->info->description);
    }
  }
  fclib_delete_local(f);
  std::free(f);
  return err;
}

std::string WriteLocal(const char *path, const Local &p, const Solution *solution,
                       const Solution *guess) {
  if (access(path, F_OK) == 0) return "the file exists (libfclib does not overwrite)";
  std::vector<int> rowptr = p.rowptr, col = p.col;
  std::vector<double> val = p.val, q = p.q, mu = p.mu;
  fclib_matrix W{};
  W.nzmax = (int)val.size();
  W.m = W.n = p.n;
  W.p = rowptr.data();
  W.i = col.data();
  W.x = val.data();
  W.nz = -2;
  std::vector<char> title = CString(p.title), description = CString(p.description),
                    math = CString("");
  fclib_info info{title.data(), description.data(), math.data()};
  fclib_local f{};
  f.W = &W;
  f.q = q.data();
  f.mu = mu.data();
  f.spacedim = 3;
  f.info = &info;
  if (!fclib_write_local(&f, path)) return "fclib_write_local failed";
  auto as_fclib = [](const Solution &s, std::vector<double> *r, std::vector<double> *u) {
    *r = s.r;
    *u = s.u;
    fclib_solution out{};
    out.r = r->data();
    out.u = u->data();
    return out;
  };
  std::vector<double> r, u;
  if (solution) {
    fclib_solution s = as_fclib(*solution, &r, &u);
    if (!fclib_write_solution(&s, path)) return "fclib_write_solution failed";
  }
  if (guess) {
    fclib_solution g = as_fclib(*guess, &r, &u);
    if (!fclib_write_guesses(1, &g, path)) return "fclib_write_guesses failed";
  }
  return "";
}

std::string ReadSolution(const char *path, bool guess, int n, Solution *s) {
  fclib_solution *f = nullptr;
  int count = 1;
  if (guess) {
    // libfclib opens the file read-write to read guesses.
    if (access(path, W_OK) != 0) return "reading /guesses needs write access to the file (libfclib opens it read-write)";
    f = fclib_read_guesses(path, &count);
  } else {
    f = fclib_read_solution(path);
  }
  if (!f || count < 1) return guess ? "libfclib could not read /guesses" : "libfclib could not read /solution";
  s->r.assign(f->r, f->r + n);
  s->u.assign(f->u, f->u + n);
  fclib_delete_solutions(f, count);
  return "";
}

} // namespace delassus::fclib_raw
