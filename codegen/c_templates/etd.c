/* onboard exponential integrator: ETDRK4 (Cox & Matthews 2002) with a block-diagonal linear
 * part, an embedded error estimate, step sizes on a dyadic grid and dense output.
 * Compiled into the same library as driver.c (its own translation unit, so the explicit
 * methods of driver.c are compiled exactly as before), calling the same CasADi-generated
 * ONBOARD_RHS(t, x, u, p) and ONBOARD_OUT(t, x, u, p).
 *
 * Splitting x' = f(t, x) = A x + N(t, x), N = f - A x (exact for any A). A is constant and
 * block-diagonal (blocks of state indices, chosen in Python: simulate/exponential.py); its
 * phi-functions phi_k(h A) are computed in Python per step-size level and handed over as
 * packed block matrices. One step of size h from (t, x):
 *   Nx = N(t, x)
 *   a  = Eh x + Ph Nx                      Na = N(t + h/2, a)
 *   b  = Eh x + Ph Na                      Nb = N(t + h/2, b)
 *   c  = Eh a + Ph (2 Nb - Nx)             Nc = N(t + h, c)
 *   x1 = E x + F1 Nx + F2 (Na + Nb) + F3 Nc
 * with E = e^{hA}, Eh = e^{hA/2}, Ph = (h/2) phi1(hA/2), F1 = h (phi1 - 3 phi2 + 4 phi3),
 * F2 = 2 h (phi2 - 2 phi3), F3 = h (4 phi3 - phi2) (phi_k at hA). Error estimate (etd_error):
 * F2 (Na - Nb) (x1 minus the solution with Nb alone at h/2: the stages) plus
 * h^4 / 32 N[-h_prev/2, 0, h/2, h] (a bound of the quadratic interpolant's error, with the
 * last accepted step's midpoint value); on the first step the embedded second-order
 * solution's difference F3 (Nx - Na - Nb + Nc).
 * Dense output at tau = theta h (the same quadratic interpolant of N through Nx, M = (Na +
 * Nb) / 2 and Nc that the final formula integrates exactly):
 *   x(tau) = E_tau x + G1 Nx + G2 (-3 Nx + 4 M - Nc) + G3 (2 Nx - 4 M + 2 Nc),
 *   E_tau = e^{tau A}, G1 = tau phi1(tau A), G2 = (tau^2 / h) phi2(tau A),
 *   G3 = 2 (tau^3 / h^2) phi3(tau A).
 *
 * Step sizes: h = H 2^-l for a level l in [l_min, L_FINE], H the output spacing (the output
 * times must be t_origin + j H, j integer). Positions are integers: (j, sub) means
 * t = t_origin + (j + sub / 2^L_FINE) H. A fine step (l >= 0) stays inside one output
 * interval; a coarse step (l < 0) spans 2^-l output intervals from an aligned j and gives the
 * outputs inside it by dense output. Step control: err = RMS of err_i / (atol_i + rtol
 * max(|x_i|, |x1_i|)); fac = 0.9 err^(-1/3); rejected (err > 1): l += min(4, max(1,
 * ceil(log2(1 / fac)))); accepted with fac >= 2.5 (twice the step, 8x the error, still
 * within the tolerance): one level coarser next time (when aligned).
 * The linear part: x = T z with B = T^-1 A T block-diagonal (T the real eigenbasis of the
 * Jacobian, or the identity with the stiff blocks of the Jacobian itself); the step runs in
 * z (N_z = T^-1 f(t, T z) - B z), the error control, the limits and the outputs in x.
 * A level whose matrices are not there yet stops the call with need_level set (Python
 * computes it and calls again; the state buffer keeps everything).
 */
#include "onboard_eval.h"

/* the same struct as onboard_call_t of driver.c (codegen/driver.py checks the size) */
typedef struct {
  int method, nx, nu, ny;
  const double* p;
  int n_table;
  const double* t_table;
  const double* u_table;
  int n_out;
  const double* t_out;
  double rtol;
  const double* atol;
  double h_fixed;
  double h_min, h_max;
  long max_steps;
  const double* x_limit;
  double* state;
  double* x_out;
  double* y_out;
  long n_done, n_steps, n_rejected, n_rhs;
  int bad_component;
  double t_bad;
} etd_call_t;

#define L_FINE 30        /* finest level: H / 2^30 */
#define L_COARSE 4       /* coarsest level: 16 H */
#define N_LEVELS (L_FINE + L_COARSE + 1)

/* The linear part and its phi-function matrices (mirrored by codegen/driver.py EtdOperator) */
typedef struct {
  int nx, n_blocks;
  const int* index;        /* state indices of the blocks, concatenated (nx) */
  const int* block_start;  /* n_blocks + 1 offsets into index */
  const int* matrix_start; /* n_blocks + 1 offsets of each block's b x b matrix (row-major) */
  int block_doubles;       /* matrix_start[n_blocks]: doubles of one packed block matrix */
  const double* A;         /* the linear part B of z' = B z + N_z, packed */
  const double* T;         /* x = T z (nx x nx column-major), NULL: z = x */
  const double* Tinv;      /* z = Tinv x (column-major), NULL with T */
  int l_min;               /* coarsest level allowed (>= -L_COARSE) */
  const double* const* level; /* N_LEVELS pointers, level l at [l + L_COARSE]; NULL: missing */
  const long long* out_index; /* per output time of the call: j (t_out = t_origin + j H) */
  int need_level;          /* out: the missing level, or -1000 */
  int small_blocks;        /* set by the driver: 1 when index is 0 .. nx-1 in order and
                              every block is 1 x 1 or 2 x 2 (the eigenbasis' blocks) */
} etd_operator_t;

/* state buffer (doubles) */
enum { S_T0 = 0, S_H, S_J, S_SUB, S_LEVEL, S_HAVE, S_J_OLD, S_LEVEL_OLD, S_STARTED, S_H_PREV,
       S_HEADER };
/* then z, z_old, Nx, M, Nc (the step in z), x = T z, and M of the last accepted step (nx each) */

typedef struct {
  const etd_call_t* c;
  const etd_operator_t* op;
  double* u;
  eval_t rhs, out;
  long n_rhs;
  double *f, *v, *xs, *v2;  /* scratch */
} problem_t;

/* inputs u(t): the table of driver.c (onboard_eval.h) */
static void input_at(problem_t* P, double t) {
  const etd_call_t* c = P->c;
  input_table_at(c->nu, c->n_table, c->t_table, c->u_table, t, P->u);
}

/* is the block structure of op 1 x 1 and 2 x 2 blocks of consecutive states, in order? */
static int small_blocks(const etd_operator_t* op) {
  int b, i;
  for (i = 0; i < op->nx; ++i) if (op->index[i] != i) return 0;
  for (b = 0; b < op->n_blocks; ++b) if (op->block_start[b + 1] - op->block_start[b] > 2) return 0;
  return 1;
}

/* y = M v (acc = 0) or y += M v (acc = 1) for a packed block-diagonal matrix M; with
 * small_blocks the 1 x 1 and 2 x 2 blocks are multiplied out directly (no index lookup,
 * no inner loops; the sums may round differently in the last bit) */
static void bmv(const etd_operator_t* op, const double* M, const double* v, double* y, int acc) {
  int b, r, k;
  if (op->small_blocks) {
    const int* start = op->block_start;
    for (b = 0; b < op->n_blocks; ++b) {
      const int i = start[b];
      const double* m = M + op->matrix_start[b];
      if (start[b + 1] - i == 1) {
        const double s = m[0] * v[i];
        if (acc) y[i] += s; else y[i] = s;
      } else {
        const double v0 = v[i], v1 = v[i + 1];
        const double s0 = m[0] * v0 + m[1] * v1, s1 = m[2] * v0 + m[3] * v1;
        if (acc) { y[i] += s0; y[i + 1] += s1; } else { y[i] = s0; y[i + 1] = s1; }
      }
    }
    return;
  }
  for (b = 0; b < op->n_blocks; ++b) {
    const int* idx = op->index + op->block_start[b];
    const int bs = op->block_start[b + 1] - op->block_start[b];
    const double* m = M + op->matrix_start[b];
    for (r = 0; r < bs; ++r) {
      double s = 0.0;
      for (k = 0; k < bs; ++k) s += m[r * bs + k] * v[idx[k]];
      if (acc) y[idx[r]] += s; else y[idx[r]] = s;
    }
  }
}

/* y = M0 v0 + M1 v1 + M2 v2 + M3 v3 (added in that order) for four packed block-diagonal
 * matrices (the final formula of a step, the dense output): one pass with small_blocks */
static void bmv4(const etd_operator_t* op, const double* const M[4], const double* v0,
                 const double* v1, const double* v2, const double* v3, double* y) {
  int b;
  if (!op->small_blocks) {
    bmv(op, M[0], v0, y, 0); bmv(op, M[1], v1, y, 1);
    bmv(op, M[2], v2, y, 1); bmv(op, M[3], v3, y, 1);
    return;
  }
  for (b = 0; b < op->n_blocks; ++b) {
    const int i = op->block_start[b], at = op->matrix_start[b];
    const double *m0 = M[0] + at, *m1 = M[1] + at, *m2 = M[2] + at, *m3 = M[3] + at;
    if (op->block_start[b + 1] - i == 1) {
      y[i] = ((m0[0] * v0[i] + m1[0] * v1[i]) + m2[0] * v2[i]) + m3[0] * v3[i];
    } else {
      const int j = i + 1;
      y[i] = (((m0[0] * v0[i] + m0[1] * v0[j]) + (m1[0] * v1[i] + m1[1] * v1[j]))
              + (m2[0] * v2[i] + m2[1] * v2[j])) + (m3[0] * v3[i] + m3[1] * v3[j]);
      y[j] = (((m0[2] * v0[i] + m0[3] * v0[j]) + (m1[2] * v1[i] + m1[3] * v1[j]))
              + (m2[2] * v2[i] + m2[3] * v2[j])) + (m3[2] * v3[i] + m3[3] * v3[j]);
    }
  }
}

/* y = M v for a dense COLUMN-major nx x nx matrix (column by column: the inner loop over
 * rows has independent lanes, so the compiler vectorises it without reassociating sums;
 * four columns per pass, added one after the other as in a single-column loop, so y is
 * loaded and stored a quarter as often) */
static void dmv(int nx, const double* M, const double* v, double* y) {
  int r, k = 0;
  for (r = 0; r < nx; ++r) y[r] = 0.0;
  for (; k + 4 <= nx; k += 4) {
    const double* m0 = M + (long)k * nx;
    const double *m1 = m0 + nx, *m2 = m1 + nx, *m3 = m2 + nx;
    const double v0 = v[k], v1 = v[k + 1], v2 = v[k + 2], v3 = v[k + 3];
    for (r = 0; r < nx; ++r) y[r] = (((y[r] + m0[r] * v0) + m1[r] * v1) + m2[r] * v2) + m3[r] * v3;
  }
  for (; k < nx; ++k) {
    const double* m = M + (long)k * nx;
    const double vk = v[k];
    for (r = 0; r < nx; ++r) y[r] += m[r] * vk;
  }
}

/* y_j = M v_j for n (<= 3) vectors at once (dense column-major M, as dmv: the same sums
 * in the same order for each vector, one pass over M) */
static void dmv_many(int nx, const double* M, int n, const double* const* v, double* const* y) {
  int r, k, j;
  for (j = 0; j < n; ++j) for (r = 0; r < nx; ++r) y[j][r] = 0.0;
  for (k = 0; k + 4 <= nx; k += 4) {
    const double* m0 = M + (long)k * nx;
    const double *m1 = m0 + nx, *m2 = m1 + nx, *m3 = m2 + nx;
    for (j = 0; j < n; ++j) {
      const double v0 = v[j][k], v1 = v[j][k + 1], v2 = v[j][k + 2], v3 = v[j][k + 3];
      double* yj = y[j];
      for (r = 0; r < nx; ++r)
        yj[r] = (((yj[r] + m0[r] * v0) + m1[r] * v1) + m2[r] * v2) + m3[r] * v3;
    }
  }
  for (; k < nx; ++k) {
    const double* m = M + (long)k * nx;
    for (j = 0; j < n; ++j) {
      const double vk = v[j][k];
      double* yj = y[j];
      for (r = 0; r < nx; ++r) yj[r] += m[r] * vk;
    }
  }
}

/* x = T z (a copy without T) */
static void to_x(const etd_operator_t* op, int nx, const double* z, double* x) {
  if (op->T) dmv(nx, op->T, z, x); else memcpy(x, z, (size_t)nx * sizeof(double));
}

/* N_z(t, z) = Tinv f(t, T z) - B z into n; x = T z when the caller knows it, else NULL */
static int n_eval(problem_t* P, double t, const double* z, const double* known_x, double* n) {
  int i, nx = P->c->nx;
  const double* x = known_x;
  if (!x) { to_x(P->op, nx, z, P->xs); x = P->xs; }
  input_at(P, t);
  P->n_rhs++;
  if (eval_call(&P->rhs, 0, t, x, P->c->nu ? P->u : 0, P->c->p, P->f)) return 1;
  bmv(P->op, P->op->A, z, P->v2, 0);
  if (P->op->Tinv) { dmv(nx, P->op->Tinv, P->f, n); for (i = 0; i < nx; ++i) n[i] -= P->v2[i]; }
  else for (i = 0; i < nx; ++i) n[i] = P->f[i] - P->v2[i];
  return 0;
}

static int y_eval(problem_t* P, double t, const double* x, double* y) {
  if (P->c->ny == 0) return 0;
  input_at(P, t);
  return eval_call(&P->out, 1, t, x, P->c->nu ? P->u : 0, P->c->p, y);
}

ONBOARD_EXPORT int onboard_etd_state_size(int nx) { return S_HEADER + 7 * nx; }
ONBOARD_EXPORT long onboard_etd_call_size(void) { return (long)sizeof(etd_call_t); }
ONBOARD_EXPORT int onboard_etd_levels(void) { return N_LEVELS; }
ONBOARD_EXPORT int onboard_etd_fine(void) { return L_FINE; }
ONBOARD_EXPORT int onboard_etd_coarse(void) { return L_COARSE; }

/* a fresh state at t0, x0 (z0 = Tinv x0) with output spacing H (s) and first level l0 */
ONBOARD_EXPORT void onboard_etd_state_init(double* state, int nx, double t0, const double* z0,
                                           const double* x0, double H, int l0) {
  memset(state, 0, (size_t)onboard_etd_state_size(nx) * sizeof(double));
  state[S_T0] = t0; state[S_H] = H; state[S_LEVEL] = l0;
  memcpy(state + S_HEADER, z0, (size_t)nx * sizeof(double));
  memcpy(state + S_HEADER + 5 * nx, x0, (size_t)nx * sizeof(double));
}

ONBOARD_EXPORT double onboard_etd_state_read(const double* state, int nx, double* x) {
  memcpy(x, state + S_HEADER + 5 * nx, (size_t)nx * sizeof(double));
  return state[S_T0] + (state[S_J] + state[S_SUB] / (double)(1LL << L_FINE)) * state[S_H];
}

static const double* level_data(const etd_operator_t* op, int l) {
  return op->level[l + L_COARSE];
}

/* is a step of level l aligned at position (j, sub)? */
static int aligned(double j, double sub, int l) {
  if (l >= 0) return fmod(sub, (double)(1LL << (L_FINE - l))) == 0.0;
  return sub == 0.0 && fmod(j, (double)(1LL << (-l))) == 0.0;
}

typedef struct {
  double *x, *x_old, *nx_, *m, *nc, *na, *nb, *a, *b, *cc, *x1, *e, *tmp; /* z space */
  double *X, *X1, *EX, *zd; /* x = T z, its trial, the error in x, a dense-output z */
  double* pm;               /* M = N at the midpoint of the last accepted step */
} vecs_t;

/* one ETDRK4 step of size h from (t, x) with the matrices D of its level; x1 and the error
 * vector e; the stages Nx, M, Nc kept for the dense output */
/* the error estimate in z: with the last accepted step (h_prev > 0) the stage term
 * F2 (Na - Nb) (x1 minus the solution with Nb alone at h/2) into e and the bound
 * h^4 / 32 N[-h_prev/2, 0, h/2, h] of the quadratic interpolant's error integrated over the
 * step (third divided difference, the kernel e^{(h-s)B} bounded by 1) into tmp; on the
 * first step F3 (Nx - Na - Nb + Nc) into e (the embedded second-order solution) */
static void etd_error(const etd_operator_t* op, int nx, const double* F2, const double* F3,
                      double h, double h_prev, const vecs_t* v, double* w) {
  int i;
  if (h_prev > 0.0) {
    const double t0 = -0.5 * h_prev, t2 = 0.5 * h, t3 = h;  /* node t1 = 0 */
    const double w0 = 1.0 / ((t0) * (t0 - t2) * (t0 - t3));
    const double w1 = 1.0 / ((-t0) * (-t2) * (-t3));
    const double w2 = 1.0 / ((t2 - t0) * (t2) * (t2 - t3));
    const double w3 = 1.0 / ((t3 - t0) * (t3) * (t3 - t2));
    const double scale = h * h * h * h / 32.0;
    for (i = 0; i < nx; ++i) w[i] = v->na[i] - v->nb[i];
    bmv(op, F2, w, v->e, 0);
    for (i = 0; i < nx; ++i)   /* the interpolation term, into tmp */
      v->tmp[i] = scale * (w0 * v->pm[i] + w1 * v->nx_[i] + w2 * v->m[i] + w3 * v->nc[i]);
  } else {
    for (i = 0; i < nx; ++i) w[i] = v->nx_[i] - v->na[i] - v->nb[i] + v->nc[i];
    bmv(op, F3, w, v->e, 0);
  }
}

static int etd_step(problem_t* P, const double* D, double t, double h, double h_prev,
                    vecs_t* v) {
  const etd_operator_t* op = P->op;
  const int nx = P->c->nx, bd = op->block_doubles;
  const double *E = D, *Eh = D + bd, *Ph = D + 2 * bd, *F1 = D + 3 * bd, *F2 = D + 4 * bd,
               *F3 = D + 5 * bd;
  int i;
  if (n_eval(P, t, v->x, v->X, v->nx_)) return 1;
  bmv(op, Eh, v->x, v->tmp, 0);                   /* tmp = Eh x */
  memcpy(v->a, v->tmp, nx * sizeof(double)); bmv(op, Ph, v->nx_, v->a, 1);
  if (n_eval(P, t + 0.5 * h, v->a, NULL, v->na)) return 1;
  memcpy(v->b, v->tmp, nx * sizeof(double)); bmv(op, Ph, v->na, v->b, 1);
  if (n_eval(P, t + 0.5 * h, v->b, NULL, v->nb)) return 1;
  for (i = 0; i < nx; ++i) P->v[i] = 2.0 * v->nb[i] - v->nx_[i];
  bmv(op, Eh, v->a, v->cc, 0); bmv(op, Ph, P->v, v->cc, 1);
  if (n_eval(P, t + h, v->cc, NULL, v->nc)) return 1;
  for (i = 0; i < nx; ++i) { v->m[i] = 0.5 * (v->na[i] + v->nb[i]); P->v[i] = v->na[i] + v->nb[i]; }
  {
    const double* const Fs[4] = {E, F1, F2, F3};
    bmv4(op, Fs, v->x, v->nx_, P->v, v->nc, v->x1);
  }
  etd_error(op, nx, F2, F3, h, h_prev, v, P->v);
  if (op->T) {               /* X1 = T x1, EX = T e (and T tmp) in one pass over T */
    const double* zs[3] = {v->x1, v->e, v->tmp};
    double* xs[3] = {v->X1, v->EX, P->xs};
    dmv_many(nx, op->T, h_prev > 0.0 ? 3 : 2, zs, xs);
  } else {
    memcpy(v->X1, v->x1, nx * sizeof(double)); memcpy(v->EX, v->e, nx * sizeof(double));
    memcpy(P->xs, v->tmp, nx * sizeof(double));
  }
  if (h_prev > 0.0)          /* |stage term| + |interpolation term|, each in x */
    for (i = 0; i < nx; ++i) v->EX[i] = fabs(v->EX[i]) + fabs(P->xs[i]);
  return 0;
}

static double err_norm(const etd_call_t* c, const vecs_t* v, double* scaled) {
  double s = 0.0;
  int i;
  for (i = 0; i < c->nx; ++i) {
    double sc = c->atol[i] + c->rtol * fmax(fabs(v->X[i]), fabs(v->X1[i]));
    scaled[i] = v->EX[i] / sc;
    s += scaled[i] * scaled[i];
  }
  return sqrt(s / c->nx);
}

/* dense output of the stored coarse step (level l_old < 0, from j_old) at output index J */
static void dense(const etd_operator_t* op, int nx, const double* D, int l_old, double j_old,
                  double J, const vecs_t* v, double* xo, double* w1, double* w2) {
  const int bd = op->block_doubles, m = 1 << (-l_old);
  const int q = (int)(J - j_old); /* 1 .. m - 1 */
  const double* G = D + 6 * bd + (long)(q - 1) * 4 * bd;
  int i;
  double* zo = v->zd;
  for (i = 0; i < nx; ++i) {
    w1[i] = -3.0 * v->nx_[i] + 4.0 * v->m[i] - v->nc[i];
    w2[i] = 2.0 * v->nx_[i] - 4.0 * v->m[i] + 2.0 * v->nc[i];
  }
  const double* const Gs[4] = {G, G + bd, G + 2 * bd, G + 3 * bd};
  bmv4(op, Gs, v->x_old, v->nx_, w1, w2, zo);
  to_x(op, nx, zo, xo);
  (void)m;
}

/* the step collapsed below the finest level: a non-finite trial state, else the largest
 * scaled error */
static int collapse(int nx, const vecs_t* v, int* bad) {
  double emax = -1.0;
  int i, why;
  *bad = first_bad(nx, v->X1, NULL, &why);
  if (*bad >= 0) return ST_NONFINITE;
  for (i = 0; i < nx; ++i) if (fabs(v->tmp[i]) > emax) { emax = fabs(v->tmp[i]); *bad = i; }
  return ST_HMIN;
}

static int run_etd(problem_t* P, vecs_t* v, long* n_steps, long* n_rej, int* n_done, int* bad,
                   double* t_bad) {
  const etd_call_t* c = P->c;
  etd_operator_t* op = (etd_operator_t*)P->op;
  const int nx = c->nx;
  const double FINE = (double)(1LL << L_FINE);
  double* state = c->state;
  const double t0 = state[S_T0], H = state[S_H];
  double j = state[S_J], sub = state[S_SUB], j_old = state[S_J_OLD];
  int level = (int)state[S_LEVEL], have = (int)state[S_HAVE], l_old = (int)state[S_LEVEL_OLD];
  int status = ST_OK, k, why;
  double* scratch = (double*)calloc(2 * (size_t)nx, sizeof(double));
  op->need_level = -1000;
  if (!scratch) return ST_EVAL;
  if (state[S_STARTED] == 0.0) {
    if ((*bad = first_bad(nx, v->X, c->x_limit, &why)) >= 0) { *t_bad = t0; status = why; goto done; }
    state[S_STARTED] = 1.0;
  }
  for (k = 0; k < c->n_out; ++k) {
    const double J = (double)op->out_index[k];
    double* xo = c->x_out + (long)k * nx;
    for (;;) {
      double t, h, err, fac;
      const double* D;
      int l;
      if (J == j && sub == 0.0) { memcpy(xo, v->X, nx * sizeof(double)); break; }
      if (have && J > j_old && J < j) {
        dense(op, nx, level_data(op, l_old), l_old, j_old, J, v, xo, scratch, scratch + nx);
        break;
      }
      if (J < j || (J == j && sub > 0.0)) { status = ST_EVAL; *t_bad = c->t_out[k]; goto done; }
      if (*n_steps + *n_rej >= c->max_steps) { status = ST_MAXSTEPS; *t_bad = t0 + (j + sub / FINE) * H; goto done; }
      l = level < op->l_min ? op->l_min : level;
      while (l < L_FINE && !aligned(j, sub, l)) ++l;
      D = level_data(op, l);
      if (!D) { op->need_level = l; level = l; goto done; }
      h = H * ldexp(1.0, -l);
      t = t0 + (j + sub / FINE) * H;
      have = 0;
      if (etd_step(P, D, t, h, state[S_H_PREV], v)) { status = ST_EVAL; goto done; }
      err = err_norm(c, v, v->tmp);
      fac = (err > 0.0) ? 0.9 * pow(err, -1.0 / 3.0) : 10.0;
      if (!(isfinite(err) && err <= 1.0)) { /* rejected */
        int drop = isfinite(err) ? (int)fmin(4.0, fmax(1.0, ceil(log2(1.0 / fac)))) : 4;
        (*n_rej)++;
        level = l + drop;
        if (level > L_FINE) { status = collapse(nx, v, bad); *t_bad = t; goto done; }
        continue;
      }
      (*n_steps)++;
      memcpy(v->x_old, v->x, nx * sizeof(double));
      memcpy(v->x, v->x1, nx * sizeof(double));
      memcpy(v->X, v->X1, nx * sizeof(double));
      memcpy(v->pm, v->m, nx * sizeof(double));
      state[S_H_PREV] = h;
      if (l < 0) { have = 1; j_old = j; l_old = l; j += (double)(1LL << (-l)); }
      else {
        sub += (double)(1LL << (L_FINE - l));
        if (sub >= FINE) { sub = 0.0; j += 1.0; }
      }
      level = (fac >= 2.5) ? l - 1 : l; /* one level coarser when 8x the error still fits */
      if ((*bad = first_bad(nx, v->X, c->x_limit, &why)) >= 0) {
        status = why; *t_bad = t0 + (j + sub / FINE) * H; goto done;
      }
    }
    if (y_eval(P, c->t_out[k], xo, c->y_out + (long)k * c->ny)) { status = ST_EVAL; goto done; }
    *n_done = k + 1;
  }
done:
  state[S_J] = j; state[S_SUB] = sub; state[S_LEVEL] = level; state[S_HAVE] = have;
  state[S_J_OLD] = j_old; state[S_LEVEL_OLD] = l_old;
  free(scratch);
  return status;
}

/* Integrate through the output times of the call with the operator op (module comment). */
ONBOARD_EXPORT int onboard_etd_integrate(etd_call_t* call, etd_operator_t* op) {
  problem_t P;
  vecs_t v;
  const int nx = call->nx;
  int status = ST_EVAL, n_done = 0, bad = -1;
  long n_steps = 0, n_rej = 0;
  double t_bad = NAN;
  double* work = (double*)calloc(14 * (size_t)nx + 1, sizeof(double));
  memset(&P, 0, sizeof(P));
  memset(&v, 0, sizeof(v));
  P.c = call; P.op = op;
  op->small_blocks = small_blocks(op);
  P.u = (double*)calloc(call->nu > 0 ? call->nu : 1, sizeof(double));
  v.x = call->state + S_HEADER; v.x_old = v.x + nx; v.nx_ = v.x_old + nx; v.m = v.nx_ + nx;
  v.nc = v.m + nx; v.X = v.nc + nx; v.pm = v.X + nx;
  if (work && P.u) {
    v.na = work; v.nb = work + nx; v.a = work + 2 * nx; v.b = work + 3 * nx;
    v.cc = work + 4 * nx; v.x1 = work + 5 * nx; v.e = work + 6 * nx; v.tmp = work + 7 * nx;
    P.f = work + 8 * nx; P.v = work + 9 * nx; P.xs = work + 10 * nx; P.v2 = work + 11 * nx;
    v.X1 = work + 12 * nx; v.EX = work + 13 * nx; v.zd = P.xs; /* zd only between steps */
    if (eval_alloc(&P.rhs, 0) == 0 && eval_alloc(&P.out, 1) == 0)
      status = run_etd(&P, &v, &n_steps, &n_rej, &n_done, &bad, &t_bad);
  }
  call->n_done = n_done; call->n_steps = n_steps; call->n_rejected = n_rej;
  call->n_rhs = P.n_rhs; call->bad_component = bad; call->t_bad = t_bad;
  if (P.rhs.arg) eval_free(&P.rhs, 0);
  if (P.out.arg) eval_free(&P.out, 1);
  free(P.u); free(work);
  return status;
}
