/* siconos-fc: solves one FCLIB local problem with a Siconos numerics solver, for tools/bench-fc
 * (an optional benchmark dependency; built only when libsiconos-numerics-dev is installed).
 *
 *   siconos-fc FILE NSGS|NSN_AC|NSN_FB TOL MAX_IT MIN_SECONDS
 *
 * Reads the file with libfclib and builds W as Siconos' sparse-block matrix, as Siconos' own
 * FCLIB reader does (Debian's Siconos is built without FCLIB). Solves from r = u = 0 with the
 * solver's default options apart from the tolerance and iteration cap, repeating the solve
 * until MIN_SECONDS have passed, and prints one JSON line: iterations, Siconos' own error,
 * the residual e/max(|q|,|r|,|u|) recomputed here with the natural map of DESIGN.md (the
 * formula delassus reports as "siconos"), info (0 = converged) and the median seconds per solve. */
#include <fclib.h>

#include "SiconosConfig.h"
#ifdef SICONOS_INT64
#define CS_LONG
#endif
#include <suitesparse/cs.h> /* Siconos keeps CSparseMatrix opaque: the struct is CXSparse's */

#include "CSparseMatrix.h"
#include "FrictionContactProblem.h"
#include "Friction_cst.h"
#include "NonSmoothDrivers.h"
#include "NumericsMatrix.h"
#include "NumericsVerbose.h"
#include "SolverOptions.h"
#include "SparseBlockMatrix.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* u = W r + q with W in FCLIB compressed rows */
static void mult(const struct fclib_matrix *W, const double *r, const double *q, double *u) {
  for (int i = 0; i < W->m; i++) {
    double s = q[i];
    for (int k = W->p[i]; k < W->p[i + 1]; k++) s += W->x[k] * r[W->i[k]];
    u[i] = s;
  }
}

static void project(double mu, double z[3]) {
  const double zn = z[0], zt = hypot(z[1], z[2]);
  if (zt <= mu * zn) return;
  if (mu * zt <= -zn || zt == 0) {
    z[0] = z[1] = z[2] = 0;
    return;
  }
  const double a = (zn + mu * zt) / (1 + mu * mu);
  z[0] = a;
  z[1] *= mu * a / zt;
  z[2] *= mu * a / zt;
}

/* e/max(|q|,|r|,|u|), e = |r - P_K(r - (u + [mu |u_T|, 0, 0]))| */
static double residual(const struct fclib_local *p, const double *r) {
  const int n = p->W->m;
  double *u = malloc(sizeof(double) * n), e = 0, nq = 0, nr = 0, nu = 0;
  mult(p->W, r, p->q, u);
  for (int a = 0; a < n / 3; a++) {
    const double *ra = r + 3 * a, *ua = u + 3 * a, mu = p->mu[a];
    double z[3] = {ra[0] - ua[0] - mu * hypot(ua[1], ua[2]), ra[1] - ua[1], ra[2] - ua[2]};
    project(mu, z);
    for (int d = 0; d < 3; d++) e += (ra[d] - z[d]) * (ra[d] - z[d]);
  }
  for (int i = 0; i < n; i++) {
    nq += p->q[i] * p->q[i];
    nr += r[i] * r[i];
    nu += u[i] * u[i];
  }
  free(u);
  double d = sqrt(nq);
  if (sqrt(nr) > d) d = sqrt(nr);
  if (sqrt(nu) > d) d = sqrt(nu);
  return d > 0 ? sqrt(e) / d : sqrt(e);
}

int main(int argc, char **argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: %s FILE NSGS|NSN_AC|NSN_FB TOL MAX_IT MIN_SECONDS\n", argv[0]);
    return 2;
  }
  const char *file = argv[1], *name = argv[2];
  const double tol = atof(argv[3]), min_seconds = atof(argv[5]);
  const int max_it = atoi(argv[4]);
  int id;
  if (!strcmp(name, "NSGS")) id = SICONOS_FRICTION_3D_NSGS;
  else if (!strcmp(name, "NSN_AC")) id = SICONOS_FRICTION_3D_NSN_AC;
  else if (!strcmp(name, "NSN_FB")) id = SICONOS_FRICTION_3D_NSN_FB;
  else {
    fprintf(stderr, "siconos-fc: unknown solver %s (NSGS, NSN_AC, NSN_FB)\n", name);
    return 2;
  }
  struct fclib_local *fp = fclib_read_local(file);
  if (!fp || fp->spacedim != 3 || fp->W->nz != -2) {
    fprintf(stderr, "siconos-fc: %s is not a 3D FCLIB local problem with W in compressed rows\n", file);
    return 1;
  }
  const int n = fp->W->m, nnz = fp->W->p[n];
  numerics_set_verbose(0);

  FrictionContactProblem *p = frictionContactProblem_new();
  p->dimension = 3;
  p->numberOfContacts = n / 3;
  p->q = fp->q;
  p->mu = fp->mu;
  p->M = NM_create(NM_SPARSE_BLOCK, n, n);
  CSparseMatrix W;
  W.nzmax = nnz;
  W.m = n;
  W.n = n;
  W.nz = -2;
  W.p = malloc(sizeof(CS_INT) * (n + 1));
  W.i = malloc(sizeof(CS_INT) * nnz);
  W.x = fp->W->x;
  for (int k = 0; k <= n; k++) W.p[k] = fp->W->p[k];
  for (int k = 0; k < nnz; k++) W.i[k] = fp->W->i[k];
  if (SBM_from_csparse(3, &W, p->M->matrix1)) {
    fprintf(stderr, "siconos-fc: SBM_from_csparse failed on %s\n", file);
    return 1;
  }

  double *r = calloc(n, sizeof(double)), *u = calloc(n, sizeof(double));
  double times[10000];
  int reps = 0, info = 0, iterations = 0;
  double error = 0;
  const double t_all = now();
  do {
    memset(r, 0, sizeof(double) * n);
    memset(u, 0, sizeof(double) * n);
    SolverOptions *opt = solver_options_create(id);
    opt->dparam[SICONOS_DPARAM_TOL] = tol;
    opt->iparam[SICONOS_IPARAM_MAX_ITER] = max_it;
    const double t0 = now();
    info = fc3d_driver(p, r, u, opt);
    times[reps++] = now() - t0;
    iterations = opt->iparam[SICONOS_IPARAM_ITER_DONE];
    error = opt->dparam[SICONOS_DPARAM_RESIDU];
    solver_options_delete(opt);
  } while (now() - t_all < min_seconds && reps < 10000);
  qsort(times, reps, sizeof(double), cmp);
  printf("{\"file\": \"%s\", \"solver\": \"%s\", \"contacts\": %d, \"iterations\": %d, "
         "\"error_siconos\": %.6e, \"residual\": %.6e, \"info\": %d, \"seconds\": %.6e, "
         "\"repetitions\": %d}\n",
         file, name, n / 3, iterations, error, residual(fp, r), info, times[reps / 2], reps);
  return 0;
}
