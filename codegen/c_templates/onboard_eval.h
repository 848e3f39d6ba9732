/* onboard: what driver.c and etd.c share (each includes this header; codegen/compile.py
 * copies it next to them and hashes it into the compile cache key):
 * the CasADi types and the prototypes of ONBOARD_RHS(t, x, u, p) -> xdot and
 * ONBOARD_OUT(t, x, u, p) -> y, their work memory (eval_t, eval_alloc, eval_free, eval_call),
 * the status codes, the input table u(t) (linear in t, constant outside) and the divergence
 * check of a state vector. */
#ifndef ONBOARD_EVAL_H
#define ONBOARD_EVAL_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef casadi_real
#define casadi_real double
#endif
#ifndef casadi_int
#define casadi_int long long int
#endif

#ifndef ONBOARD_EXPORT
#define ONBOARD_EXPORT __attribute__((visibility("default")))
#endif

#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)

int ONBOARD_RHS(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int CAT(ONBOARD_RHS, _work)(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w);
int CAT(ONBOARD_RHS, _checkout)(void);
void CAT(ONBOARD_RHS, _release)(int mem);
int ONBOARD_OUT(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int CAT(ONBOARD_OUT, _work)(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w);
int CAT(ONBOARD_OUT, _checkout)(void);
void CAT(ONBOARD_OUT, _release)(int mem);

#if !defined(ONBOARD_ST_OK) || !defined(ONBOARD_ST_NONFINITE) || !defined(ONBOARD_ST_LIMIT) || \
    !defined(ONBOARD_ST_HMIN) || !defined(ONBOARD_ST_MAXSTEPS) || !defined(ONBOARD_ST_EVAL)
#error "compile with the ONBOARD_ST_* status codes of onboard.codegen.driver.Status"
#endif
enum {
  ST_OK = ONBOARD_ST_OK, ST_NONFINITE = ONBOARD_ST_NONFINITE, ST_LIMIT = ONBOARD_ST_LIMIT,
  ST_HMIN = ONBOARD_ST_HMIN, ST_MAXSTEPS = ONBOARD_ST_MAXSTEPS, ST_EVAL = ONBOARD_ST_EVAL
};

/* work memory of one CasADi function */
typedef struct {
  const casadi_real** arg;
  casadi_real** res;
  casadi_int* iw;
  casadi_real* w;
  int mem;
} eval_t;

static int eval_alloc(eval_t* e, int is_out) {
  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  if (is_out) CAT(ONBOARD_OUT, _work)(&sz_arg, &sz_res, &sz_iw, &sz_w);
  else CAT(ONBOARD_RHS, _work)(&sz_arg, &sz_res, &sz_iw, &sz_w);
  e->arg = (const casadi_real**)calloc(sz_arg > 4 ? sz_arg : 4, sizeof(casadi_real*));
  e->res = (casadi_real**)calloc(sz_res > 1 ? sz_res : 1, sizeof(casadi_real*));
  e->iw = (casadi_int*)calloc(sz_iw > 1 ? sz_iw : 1, sizeof(casadi_int));
  e->w = (casadi_real*)calloc(sz_w > 1 ? sz_w : 1, sizeof(casadi_real));
  e->mem = is_out ? CAT(ONBOARD_OUT, _checkout)() : CAT(ONBOARD_RHS, _checkout)();
  return (e->arg && e->res && e->iw && e->w) ? 0 : 1;
}

static void eval_free(eval_t* e, int is_out) {
  if (is_out) CAT(ONBOARD_OUT, _release)(e->mem);
  else CAT(ONBOARD_RHS, _release)(e->mem);
  free((void*)e->arg); free(e->res); free(e->iw); free(e->w);
}

/* result = F(t, x, u, p) for F = ONBOARD_OUT (is_out) or ONBOARD_RHS; nonzero on failure */
static int eval_call(eval_t* e, int is_out, double t, const double* x, const double* u,
                     const double* p, double* result) {
  double tt = t;
  e->arg[0] = &tt; e->arg[1] = x; e->arg[2] = u; e->arg[3] = p;
  e->res[0] = result;
  return is_out ? ONBOARD_OUT(e->arg, e->res, e->iw, e->w, e->mem)
                : ONBOARD_RHS(e->arg, e->res, e->iw, e->w, e->mem);
}

/* the inputs u (nu) at time t from the table t_table[n], u_table[n * nu]: linear in t,
 * constant outside the table, zero without one */
static void input_table_at(int nu, int n, const double* t_table, const double* u_table,
                           double t, double* u) {
  int j, lo, hi, mid;
  double s;
  if (nu == 0) return;
  if (n <= 0) { for (j = 0; j < nu; ++j) u[j] = 0.0; return; }
  if (n == 1 || t <= t_table[0]) { for (j = 0; j < nu; ++j) u[j] = u_table[j]; return; }
  if (t >= t_table[n - 1]) {
    for (j = 0; j < nu; ++j) u[j] = u_table[(n - 1) * nu + j];
    return;
  }
  lo = 0; hi = n - 1;
  while (hi - lo > 1) { mid = (lo + hi) / 2; if (t_table[mid] <= t) lo = mid; else hi = mid; }
  s = (t - t_table[lo]) / (t_table[hi] - t_table[lo]);
  for (j = 0; j < nu; ++j) u[j] = (1.0 - s) * u_table[lo * nu + j] + s * u_table[hi * nu + j];
}

/* index of the first component of x that is non-finite (*why = ST_NONFINITE) or beyond
 * |x_i| > limit[i] (*why = ST_LIMIT; no limit check with limit NULL); -1 when none */
static int first_bad(int nx, const double* x, const double* limit, int* why) {
  int i;
  for (i = 0; i < nx; ++i) {
    if (!isfinite(x[i])) { *why = ST_NONFINITE; return i; }
    if (limit && fabs(x[i]) > limit[i]) { *why = ST_LIMIT; return i; }
  }
  return -1;
}

#endif /* ONBOARD_EVAL_H */
