/* onboard integration driver: compiled TOGETHER with the CasADi-generated C of
 * ONBOARD_RHS(t, x, u, p) -> xdot and ONBOARD_OUT(t, x, u, p) -> y (both dense outputs).
 *
 * Python (simulate/integrate.py, through ctypes and codegen/driver.py) hands this driver
 * chunks of time: a list of output times; the driver steps through them in C and writes the
 * state and the outputs at every output time. The driver state (time, state, step size,
 * error memory, last step's stages) lives in a caller-owned buffer, so successive chunks
 * continue exactly as one long call would.
 *
 * Methods (codes reported by onboard_method_name)
 *   0  dopri5: Dormand-Prince 5(4) (Dormand & Prince 1980), FSAL, PI step-size control
 *      (Gustafsson / Soederlind, alpha = 0.7/5, beta = 0.4/5), dense output of order 4
 *      (Shampine's interpolant, the coefficients scipy's RK45 uses).
 *   1  rk4: classical fixed-step RK4.
 *   2  rk5: the Dormand-Prince 5th-order solution used without error control.
 * For fixed-step methods the interval between two output times is split into
 * n = ceil(dt / h) equal steps, so outputs fall on steps exactly and a step size that divides
 * the output period (the seed's 5 us) is used as is.
 *
 * Exogenous inputs u(t) come as a table (t_u[k], u[k, :]) interpolated linearly in t and held
 * constant outside the table.
 *
 * Status codes: the macros ONBOARD_ST_* given on the compiler's command line by
 * codegen/compile.py from the one table in codegen/driver.py (Status). The evaluation of the
 * CasADi functions, the input table and the divergence check are shared with etd.c
 * (onboard_eval.h).
 */
#include "onboard_eval.h"

/* layout of the caller-owned driver state buffer (doubles) */
enum { DS_T = 0, DS_H, DS_ERR_OLD, DS_T_OLD, DS_HAVE_STEP, DS_HEADER };
/* then x (nx), x_old (nx), k[7] (7 nx) */

enum { METHOD_DOPRI5 = 0, METHOD_RK4 = 1, METHOD_RK5 = 2 };
static const char* const METHOD_NAMES[] = {"dopri5", "rk4", "rk5"}; /* by code */

/* One call of onboard_integrate; mirrored field by field by codegen/driver.py (Call). */
typedef struct {
  /* in */
  int method, nx, nu, ny;
  const double* p;          /* np parameters */
  int n_table;              /* input table: t_table[n_table], u_table[n_table * nu] */
  const double* t_table;
  const double* u_table;
  int n_out;                /* output times t_out[n_out], ascending, >= current time */
  const double* t_out;
  double rtol;
  const double* atol;       /* absolute tolerance per state (nx) */
  double h_fixed;           /* step of the fixed-step methods (s) */
  double h_min, h_max;      /* bounds of the adaptive step (s) */
  long max_steps;           /* steps (accepted + rejected) allowed in this call */
  const double* x_limit;    /* |x_i| beyond x_limit[i] stops the run (nx) */
  /* in/out: driver state buffer of onboard_state_size(nx) doubles */
  double* state;
  /* out */
  double* x_out;            /* n_out * nx, row per output time */
  double* y_out;            /* n_out * ny */
  long n_done, n_steps, n_rejected, n_rhs;
  int bad_component;        /* state index that stopped the run, -1 when none */
  double t_bad;             /* time of the stop (s), NaN when none */
} onboard_call_t;

typedef struct {
  int nx, nu, ny, n_table;
  const double* p;
  const double* t_table;
  const double* u_table;
  double* u; /* nu */
  eval_t rhs, out;
  long n_rhs;
} problem_t;

static void input_at(problem_t* P, double t) {
  input_table_at(P->nu, P->n_table, P->t_table, P->u_table, t, P->u);
}

static int f_eval(problem_t* P, double t, const double* x, double* xdot) {
  input_at(P, t);
  P->n_rhs++;
  return eval_call(&P->rhs, 0, t, x, P->nu ? P->u : 0, P->p, xdot);
}

static int y_eval(problem_t* P, double t, const double* x, double* y) {
  if (P->ny == 0) return 0;
  input_at(P, t);
  return eval_call(&P->out, 1, t, x, P->nu ? P->u : 0, P->p, y);
}

/* Dormand-Prince 5(4) tableau */
static const double C2 = 1.0 / 5, C3 = 3.0 / 10, C4 = 4.0 / 5, C5 = 8.0 / 9;
static const double A21 = 1.0 / 5;
static const double A31 = 3.0 / 40, A32 = 9.0 / 40;
static const double A41 = 44.0 / 45, A42 = -56.0 / 15, A43 = 32.0 / 9;
static const double A51 = 19372.0 / 6561, A52 = -25360.0 / 2187, A53 = 64448.0 / 6561, A54 = -212.0 / 729;
static const double A61 = 9017.0 / 3168, A62 = -355.0 / 33, A63 = 46732.0 / 5247, A64 = 49.0 / 176,
                    A65 = -5103.0 / 18656;
static const double B1 = 35.0 / 384, B3 = 500.0 / 1113, B4 = 125.0 / 192, B5 = -2187.0 / 6784, B6 = 11.0 / 84;
static const double E1 = -71.0 / 57600, E3 = 71.0 / 16695, E4 = -71.0 / 1920, E5 = 17253.0 / 339200,
                    E6 = -22.0 / 525, E7 = 1.0 / 40;
/* dense output: x(t_old + s h) = x_old + h sum_i k_i (P_i1 s + P_i2 s^2 + P_i3 s^3 + P_i4 s^4) */
static const double PD[7][4] = {
    {1.0, -8048581381.0 / 2820520608, 8663915743.0 / 2820520608, -12715105075.0 / 11282082432},
    {0, 0, 0, 0},
    {0, 131558114200.0 / 32700410799, -68118460800.0 / 10900136933, 87487479700.0 / 32700410799},
    {0, -1754552775.0 / 470086768, 14199869525.0 / 1410260304, -10690763975.0 / 1880347072},
    {0, 127303824393.0 / 49829197408, -318862633887.0 / 49829197408, 701980252875.0 / 199316789632},
    {0, -282668133.0 / 205662961, 2019193451.0 / 616988883, -1453857185.0 / 822651844},
    {0, 40617522.0 / 29380423, -110615467.0 / 29380423, 69997945.0 / 29380423}};

ONBOARD_EXPORT int onboard_state_size(int nx) { return DS_HEADER + 9 * nx; }

ONBOARD_EXPORT long onboard_call_size(void) { return (long)sizeof(onboard_call_t); }

/* name of method `code`, NULL past the last method */
ONBOARD_EXPORT const char* onboard_method_name(int code) {
  return (code >= 0 && code < (int)(sizeof(METHOD_NAMES) / sizeof(METHOD_NAMES[0])))
             ? METHOD_NAMES[code] : NULL;
}

/* a fresh driver state at time t0 and state x0 (automatic first step) */
ONBOARD_EXPORT void onboard_state_init(double* state, int nx, double t0, const double* x0) {
  memset(state, 0, (size_t)onboard_state_size(nx) * sizeof(double));
  state[DS_T] = t0;
  memcpy(state + DS_HEADER, x0, (size_t)nx * sizeof(double));
}

/* the current time and state of a driver state */
ONBOARD_EXPORT double onboard_state_read(const double* state, int nx, double* x) {
  memcpy(x, state + DS_HEADER, (size_t)nx * sizeof(double));
  return state[DS_T];
}

/* scratch of one call: views into the state buffer (x, x_old, k) and work vectors */
typedef struct {
  double *x, *x_old, *k[7], *xs, *xn, *tmp;
  long n_steps, n_rej;
  int bad, n_done;
  double t_bad;
} work_t;

/* Dormand-Prince stages k[1..5] from k[0] = f(t, x), and xn = the 5th-order solution at t + h */
static int dp_stages(problem_t* P, double t, double h, const double* x, double* const* k,
                     double* xs, double* xn) {
  int i, nx = P->nx;
  for (i = 0; i < nx; ++i) xs[i] = x[i] + h * A21 * k[0][i];
  if (f_eval(P, t + C2 * h, xs, k[1])) return 1;
  for (i = 0; i < nx; ++i) xs[i] = x[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
  if (f_eval(P, t + C3 * h, xs, k[2])) return 1;
  for (i = 0; i < nx; ++i) xs[i] = x[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
  if (f_eval(P, t + C4 * h, xs, k[3])) return 1;
  for (i = 0; i < nx; ++i)
    xs[i] = x[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
  if (f_eval(P, t + C5 * h, xs, k[4])) return 1;
  for (i = 0; i < nx; ++i)
    xs[i] = x[i] + h * (A61 * k[0][i] + A62 * k[1][i] + A63 * k[2][i] + A64 * k[3][i] + A65 * k[4][i]);
  if (f_eval(P, t + h, xs, k[5])) return 1;
  for (i = 0; i < nx; ++i)
    xn[i] = x[i] + h * (B1 * k[0][i] + B3 * k[2][i] + B4 * k[3][i] + B5 * k[4][i] + B6 * k[5][i]);
  return 0;
}

/* RMS over the states of the scaled error estimate e_i / (atol_i + rtol max(|x_i|, |xn_i|));
 * the scaled errors are left in tmp */
static double dp_error(const onboard_call_t* c, double h, const double* x, const double* xn,
                       double* const* k, double* tmp) {
  double err = 0.0;
  int i, nx = c->nx;
  for (i = 0; i < nx; ++i) {
    double e = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
    double sc = c->atol[i] + c->rtol * fmax(fabs(x[i]), fabs(xn[i]));
    tmp[i] = e / sc;
    err += tmp[i] * tmp[i];
  }
  return sqrt(err / nx);
}

/* automatic first step (Hairer, Norsett & Wanner I, II.4) from k[0] = f(t, x), into *h */
static int dp_first_step(const onboard_call_t* c, problem_t* P, work_t* w, double t, double* h) {
  const double *x = w->x, *atol = c->atol;
  const double rtol = c->rtol;
  double* const* k = w->k;
  double d0 = 0, d1 = 0, d2 = 0, h0, h1, sc;
  int i, nx = c->nx;
  for (i = 0; i < nx; ++i) {
    sc = atol[i] + rtol * fabs(x[i]);
    d0 += (x[i] / sc) * (x[i] / sc); d1 += (k[0][i] / sc) * (k[0][i] / sc);
  }
  d0 = sqrt(d0 / nx); d1 = sqrt(d1 / nx);
  h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  if (h0 > c->h_max) h0 = c->h_max;
  for (i = 0; i < nx; ++i) w->xn[i] = x[i] + h0 * k[0][i];
  if (f_eval(P, t + h0, w->xn, k[1])) return 1;
  for (i = 0; i < nx; ++i) {
    sc = atol[i] + rtol * fabs(x[i]);
    d2 += ((k[1][i] - k[0][i]) / sc) * ((k[1][i] - k[0][i]) / sc);
  }
  d2 = sqrt(d2 / nx) / h0;
  h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / fmax(d1, d2), 0.2);
  *h = fmin(100 * h0, h1);
  if (*h > c->h_max) *h = c->h_max;
  return 0;
}

/* the step collapsed below h_min: a non-finite trial state, else the largest scaled error */
static int dp_collapse(int nx, work_t* w) {
  double emax = -1.0;
  int i, why;
  w->bad = first_bad(nx, w->xn, NULL, &why);
  if (w->bad >= 0) return ST_NONFINITE;
  for (i = 0; i < nx; ++i) if (fabs(w->tmp[i]) > emax) { emax = fabs(w->tmp[i]); w->bad = i; }
  return ST_HMIN;
}

/* dense output at `to` in the last step [t_old, t] (order 4) */
static void dp_dense(int nx, double t_old, double t, double to, const double* x_old,
                     double* const* k, double* xo) {
  double hh = t - t_old, s = (to - t_old) / hh, q[4];
  int i, m;
  q[0] = s; q[1] = s * s; q[2] = q[1] * s; q[3] = q[2] * s;
  for (i = 0; i < nx; ++i) {
    double acc = 0.0;
    for (m = 0; m < 7; ++m)
      acc += k[m][i] * (PD[m][0] * q[0] + PD[m][1] * q[1] + PD[m][2] * q[2] + PD[m][3] * q[3]);
    xo[i] = x_old[i] + hh * acc;
  }
}

/* method dopri5. state[DS_HAVE_STEP]: 0 fresh start, 1 k[0] = f(t, x) ready, 2 k[0..6]
 * describe the last accepted step [t_old, t] (dense output valid) and k[6] = f(t, x) (FSAL) */
static int run_dopri5(const onboard_call_t* c, problem_t* P, work_t* w) {
  const int nx = c->nx;
  double* state = c->state;
  double *x = w->x, *x_old = w->x_old;
  double* const* k = w->k;
  double t = state[DS_T], h = state[DS_H], err_old = state[DS_ERR_OLD];
  double t_old = state[DS_T_OLD];
  int mode = (int)state[DS_HAVE_STEP];
  int status = ST_OK, j, why;
  const double safety = 0.9, alpha = 0.7 / 5.0, beta = 0.4 / 5.0;
  if (err_old <= 0.0) err_old = 1e-4;
  if (mode == 0) {
    if ((w->bad = first_bad(nx, x, c->x_limit, &why)) >= 0) { status = why; w->t_bad = t; goto done; }
    if (f_eval(P, t, x, k[0])) { status = ST_EVAL; goto done; }
    if (h <= 0.0 && dp_first_step(c, P, w, t, &h)) { status = ST_EVAL; goto done; }
    t_old = t;
    memcpy(x_old, x, nx * sizeof(double));
    mode = 1;
  }
  for (j = 0; j < c->n_out; ++j) {
    double to = c->t_out[j];
    double* xo = c->x_out + (long)j * nx;
    while (t < to) {
      double err, fac;
      if (w->n_steps + w->n_rej >= c->max_steps) { status = ST_MAXSTEPS; w->t_bad = t; goto done; }
      if (mode == 2) { memcpy(k[0], k[6], nx * sizeof(double)); mode = 1; }
      if (h > c->h_max) h = c->h_max;
      if (dp_stages(P, t, h, x, k, w->xs, w->xn) || f_eval(P, t + h, w->xn, k[6])) {
        status = ST_EVAL;
        goto done;
      }
      err = dp_error(c, h, x, w->xn, k, w->tmp);
      if (!(isfinite(err) && err <= 1.0)) { /* rejected */
        w->n_rej++;
        fac = isfinite(err) ? fmax(0.2, safety * pow(err, -alpha)) : 0.25;
        h *= fac;
        if (h < c->h_min) { status = dp_collapse(nx, w); w->t_bad = t; goto done; }
        continue;
      }
      /* accepted (PI controller) */
      fac = (err == 0.0) ? 5.0 : safety * pow(err, -alpha) * pow(err_old, beta);
      fac = fmin(5.0, fmax(0.2, fac));
      err_old = fmax(err, 1e-4);
      w->n_steps++;
      memcpy(x_old, x, nx * sizeof(double));
      t_old = t;
      t = t + h;
      memcpy(x, w->xn, nx * sizeof(double));
      mode = 2;
      h *= fac;
      if ((w->bad = first_bad(nx, x, c->x_limit, &why)) >= 0) { status = why; w->t_bad = t; goto done; }
    }
    if (to == t || mode != 2) memcpy(xo, x, nx * sizeof(double));
    else dp_dense(nx, t_old, t, to, x_old, k, xo);
    if (y_eval(P, to, xo, c->y_out + (long)j * c->ny)) { status = ST_EVAL; goto done; }
    w->n_done = j + 1;
  }
done:
  state[DS_HAVE_STEP] = (double)mode;
  state[DS_T] = t; state[DS_H] = h; state[DS_ERR_OLD] = err_old; state[DS_T_OLD] = t_old;
  return status;
}

/* one classical RK4 step of size hs from (ts, x), in place */
static int rk4_step(problem_t* P, double ts, double hs, double* x, double* const* k, double* xs) {
  int i, nx = P->nx;
  if (f_eval(P, ts, x, k[0])) return 1;
  for (i = 0; i < nx; ++i) xs[i] = x[i] + 0.5 * hs * k[0][i];
  if (f_eval(P, ts + 0.5 * hs, xs, k[1])) return 1;
  for (i = 0; i < nx; ++i) xs[i] = x[i] + 0.5 * hs * k[1][i];
  if (f_eval(P, ts + 0.5 * hs, xs, k[2])) return 1;
  for (i = 0; i < nx; ++i) xs[i] = x[i] + hs * k[2][i];
  if (f_eval(P, ts + hs, xs, k[3])) return 1;
  for (i = 0; i < nx; ++i)
    x[i] += hs / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
  return 0;
}

/* one Dormand-Prince 5th-order step of size hs from (ts, x) without error control, in place */
static int rk5_step(problem_t* P, double ts, double hs, double* x, double* const* k, double* xs,
                    double* xn) {
  if (f_eval(P, ts, x, k[0]) || dp_stages(P, ts, hs, x, k, xs, xn)) return 1;
  memcpy(x, xn, P->nx * sizeof(double));
  return 0;
}

/* methods rk4 and rk5: n = ceil(dt / h_fixed) equal steps between two output times */
static int run_fixed(const onboard_call_t* c, problem_t* P, work_t* w) {
  const int nx = c->nx;
  double* x = w->x;
  double t = c->state[DS_T];
  int status = ST_OK, j, why;
  if ((w->bad = first_bad(nx, x, c->x_limit, &why)) >= 0) { status = why; w->t_bad = t; goto done; }
  for (j = 0; j < c->n_out; ++j) {
    double to = c->t_out[j], dt = to - t, hs;
    long n, s;
    if (dt > 0) {
      n = (long)ceil(dt / c->h_fixed - 1e-9);
      if (n < 1) n = 1;
      hs = dt / (double)n;
      for (s = 0; s < n; ++s) {
        double ts = t + s * hs; /* no drift: times from the interval start */
        int failed;
        if (w->n_steps >= c->max_steps) { status = ST_MAXSTEPS; w->t_bad = ts; goto done; }
        failed = (c->method == METHOD_RK4) ? rk4_step(P, ts, hs, x, w->k, w->xs)
                                           : rk5_step(P, ts, hs, x, w->k, w->xs, w->xn);
        if (failed) { status = ST_EVAL; goto done; }
        w->n_steps++;
        if ((w->bad = first_bad(nx, x, c->x_limit, &why)) >= 0) {
          status = why; w->t_bad = (s + 1 == n) ? to : t + (s + 1) * hs;
          t = w->t_bad;
          goto done;
        }
      }
      t = to;
    }
    memcpy(c->x_out + (long)j * nx, x, nx * sizeof(double));
    if (y_eval(P, to, x, c->y_out + (long)j * c->ny)) { status = ST_EVAL; goto done; }
    w->n_done = j + 1;
  }
done:
  c->state[DS_T] = t;
  return status;
}

/* Integrate through the output times of the call (see onboard_call_t); on the first call the
 * state buffer comes from onboard_state_init. Returns the status (ONBOARD_ST_*). */
ONBOARD_EXPORT int onboard_integrate(onboard_call_t* call) {
  problem_t P;
  work_t w;
  const int nx = call->nx, nu = call->nu;
  int j, status = ST_EVAL;

  memset(&P, 0, sizeof(P));
  P.nx = nx; P.nu = nu; P.ny = call->ny; P.p = call->p; P.n_table = call->n_table;
  P.t_table = call->t_table; P.u_table = call->u_table;
  P.u = (double*)calloc(nu > 0 ? nu : 1, sizeof(double));
  memset(&w, 0, sizeof(w));
  w.x = call->state + DS_HEADER;
  w.x_old = w.x + nx;
  for (j = 0; j < 7; ++j) w.k[j] = w.x_old + nx * (1 + j);
  w.xs = (double*)calloc(nx, sizeof(double));
  w.xn = (double*)calloc(nx, sizeof(double));
  w.tmp = (double*)calloc(nx, sizeof(double));
  w.bad = -1;
  w.t_bad = NAN;
  if (eval_alloc(&P.rhs, 0) == 0 && eval_alloc(&P.out, 1) == 0)
    status = (call->method == METHOD_DOPRI5) ? run_dopri5(call, &P, &w) : run_fixed(call, &P, &w);

  call->n_done = w.n_done; call->n_steps = w.n_steps; call->n_rejected = w.n_rej;
  call->n_rhs = P.n_rhs; call->bad_component = w.bad; call->t_bad = w.t_bad;
  if (P.rhs.arg) eval_free(&P.rhs, 0);
  if (P.out.arg) eval_free(&P.out, 1);
  free(P.u); free(w.xs); free(w.xn); free(w.tmp);
  return status;
}
