/* Real-time iteration for CoNi-MPC: Gauss-Newton SQP steps on the multiple-shooting OCP.
 *
 * The linearisation is CasADi-generated code (coni_lin.c, from agents/coni_mpc/ocp.py); the QP
 * is solved by HPIPM's structure-exploiting interior point (OCP form, Riccati recursion) as
 * shipped inside the casadi wheel. x0 is eliminated: stage 0 has no state variable, so the QP
 * variables are w = [u0, x1, u1, ..., xN] in delta form around the current guess.
 *
 * One handle keeps the guess (X, U) between calls; rti_step() shifts it by a fraction of an
 * interval (interpolation, not a whole node), linearises, solves, updates and returns u0.
 * Nothing here allocates after rti_create().
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hpipm_d_ocp_qp.h"
#include "hpipm_d_ocp_qp_dim.h"
#include "hpipm_d_ocp_qp_ipm.h"
#include "hpipm_d_ocp_qp_sol.h"

#include "coni_lin.h"

#ifndef NX
#error "NX (states) must be defined"
#endif
#define NU 4
#define NP 6
#define NQ_START 6 /* quaternion components 6..9 of the state */

typedef struct {
  int N;
  double X[(CONI_N + 1) * NX], U[CONI_N * NU];     /* current guess */
  double Xs[(CONI_N + 1) * NX], Us[CONI_N * NU];   /* shifted previous solution (fallback) */
  double P[CONI_N * NP];
  double Xn[CONI_N * NX], A[CONI_N * NX * NX], B[CONI_N * NX * NU];
  double q[NX], r[NU], b[NX], lbu[NU], ubu[NU], du[NU], dx[NX];
  double Qd[NX], Rd[NU], umin[NU], umax[NU];
  int have_guess;
  /* casadi work */
  const casadi_real *arg[64];
  casadi_real *res[64];
  casadi_int iw[1024];
  casadi_real *w;
  /* hpipm */
  void *dim_mem, *qp_mem, *sol_mem, *arg_mem, *ws_mem;
  struct d_ocp_qp_dim dim;
  struct d_ocp_qp qp;
  struct d_ocp_qp_sol sol;
  struct d_ocp_qp_ipm_arg ipm_arg;
  struct d_ocp_qp_ipm_ws ws;
  /* a second, more robust IPM for the rare QP the fast one does not finish */
  int has_retry;
  void *arg2_mem, *ws2_mem;
  struct d_ocp_qp_ipm_arg ipm_arg2;
  struct d_ocp_qp_ipm_ws ws2;
  int retries;
} rti_t;

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void *amalloc(size_t n) {
  void *p = NULL;
  if (posix_memalign(&p, 64, n + 64) != 0) return NULL;
  memset(p, 0, n + 64);
  return p;
}

int rti_nx(void) { return NX; }
int rti_n(void) { return CONI_N; }

void rti_free(void *h) {
  rti_t *s = (rti_t *)h;
  if (!s) return;
  free(s->dim_mem); free(s->qp_mem); free(s->sol_mem); free(s->arg_mem); free(s->ws_mem);
  free(s->arg2_mem); free(s->ws2_mem);
  free(s->w);
  free(s);
}

void *rti_create(const double *Qd, const double *Rd, const double *umin, const double *umax,
                 int iter_max, double tol, int mode, int warm_start, double mu0,
                 int retry_mode, int retry_iter_max) {
  int N = CONI_N, k;
  rti_t *s = (rti_t *)calloc(1, sizeof(rti_t));
  if (!s) return NULL;
  s->N = N;
  memcpy(s->Qd, Qd, sizeof(double) * NX);
  memcpy(s->Rd, Rd, sizeof(double) * NU);
  memcpy(s->umin, umin, sizeof(double) * NU);
  memcpy(s->umax, umax, sizeof(double) * NU);

  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  coni_lin_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  if (sz_arg > 64 || sz_res > 64 || sz_iw > 1024) { free(s); return NULL; }
  s->w = (casadi_real *)calloc(sz_w + 1, sizeof(casadi_real));

  int nx[CONI_N + 1], nu[CONI_N + 1], nbx[CONI_N + 1], nbu[CONI_N + 1], ng[CONI_N + 1],
      ns[CONI_N + 1];
  for (k = 0; k <= N; k++) {
    nx[k] = k == 0 ? 0 : NX;
    nu[k] = k < N ? NU : 0;
    nbx[k] = 0;
    nbu[k] = k < N ? NU : 0;
    ng[k] = 0;
    ns[k] = 0;
  }
  s->dim_mem = amalloc(d_ocp_qp_dim_memsize(N));
  d_ocp_qp_dim_create(N, &s->dim, s->dim_mem);
  d_ocp_qp_dim_set_all(nx, nu, nbx, nbu, ng, ns, &s->dim);
  s->qp_mem = amalloc(d_ocp_qp_memsize(&s->dim));
  d_ocp_qp_create(&s->dim, &s->qp, s->qp_mem);
  s->sol_mem = amalloc(d_ocp_qp_sol_memsize(&s->dim));
  d_ocp_qp_sol_create(&s->dim, &s->sol, s->sol_mem);
  s->arg_mem = amalloc(d_ocp_qp_ipm_arg_memsize(&s->dim));
  d_ocp_qp_ipm_arg_create(&s->dim, &s->ipm_arg, s->arg_mem);
  d_ocp_qp_ipm_arg_set_default((enum hpipm_mode)mode, &s->ipm_arg);
  d_ocp_qp_ipm_arg_set_warm_start(&warm_start, &s->ipm_arg);
  if (mu0 > 0.0) d_ocp_qp_ipm_arg_set_mu0(&mu0, &s->ipm_arg);
  d_ocp_qp_ipm_arg_set_iter_max(&iter_max, &s->ipm_arg);
  d_ocp_qp_ipm_arg_set_tol_stat(&tol, &s->ipm_arg);
  d_ocp_qp_ipm_arg_set_tol_eq(&tol, &s->ipm_arg);
  d_ocp_qp_ipm_arg_set_tol_ineq(&tol, &s->ipm_arg);
  d_ocp_qp_ipm_arg_set_tol_comp(&tol, &s->ipm_arg);
  s->ws_mem = amalloc(d_ocp_qp_ipm_ws_memsize(&s->dim, &s->ipm_arg));
  d_ocp_qp_ipm_ws_create(&s->dim, &s->ipm_arg, &s->ws, s->ws_mem);
  if (retry_mode >= 0) {
    s->has_retry = 1;
    s->arg2_mem = amalloc(d_ocp_qp_ipm_arg_memsize(&s->dim));
    d_ocp_qp_ipm_arg_create(&s->dim, &s->ipm_arg2, s->arg2_mem);
    d_ocp_qp_ipm_arg_set_default((enum hpipm_mode)retry_mode, &s->ipm_arg2);
    d_ocp_qp_ipm_arg_set_iter_max(&retry_iter_max, &s->ipm_arg2);
    d_ocp_qp_ipm_arg_set_tol_stat(&tol, &s->ipm_arg2);
    d_ocp_qp_ipm_arg_set_tol_eq(&tol, &s->ipm_arg2);
    d_ocp_qp_ipm_arg_set_tol_ineq(&tol, &s->ipm_arg2);
    d_ocp_qp_ipm_arg_set_tol_comp(&tol, &s->ipm_arg2);
    s->ws2_mem = amalloc(d_ocp_qp_ipm_ws_memsize(&s->dim, &s->ipm_arg2));
    d_ocp_qp_ipm_ws_create(&s->dim, &s->ipm_arg2, &s->ws2, s->ws2_mem);
  }

  /* constant parts: diagonal Gauss-Newton Hessian, bound indices */
  double Q[NX * NX], R[NU * NU];
  int idxbu[NU], one = 1;
  memset(Q, 0, sizeof(Q));
  memset(R, 0, sizeof(R));
  for (k = 0; k < NX; k++) Q[k * NX + k] = Qd[k];
  for (k = 0; k < NU; k++) { R[k * NU + k] = Rd[k]; idxbu[k] = k; }
  for (k = 0; k <= N; k++) {
    if (k > 0) d_ocp_qp_set_Q(k, Q, &s->qp);
    if (k < N) { d_ocp_qp_set_R(k, R, &s->qp); d_ocp_qp_set_idxbu(k, idxbu, &s->qp); }
    d_ocp_qp_set_diag_H_flag(k, &one, &s->qp);
  }
  return s;
}

/* Gradient of the state cost at a node, the quaternion reference taken in the guess's
 * hemisphere (q and -q are one attitude). */
static void state_gradient(const rti_t *s, const double *xk, const double *xr, double *q) {
  int i;
  double dot = 0.0, sgn;
  for (i = NQ_START; i < NQ_START + 4; i++) dot += xk[i] * xr[i];
  sgn = dot < 0.0 ? -1.0 : 1.0;
  for (i = 0; i < NX; i++) {
    double ref = (i >= NQ_START && i < NQ_START + 4) ? sgn * xr[i] : xr[i];
    q[i] = s->Qd[i] * (xk[i] - ref);
  }
}

/* Shift the guess by `frac` of an interval by linear interpolation between nodes. */
static void shift_guess(rti_t *s, double frac) {
  int k, i, N = s->N;
  if (frac <= 0.0) return;
  for (k = 0; k < N; k++)
    for (i = 0; i < NX; i++) s->X[k * NX + i] += frac * (s->X[(k + 1) * NX + i] - s->X[k * NX + i]);
  for (i = 0; i < NX; i++) s->X[N * NX + i] += frac * (s->X[N * NX + i] - s->X[(N - 1) * NX + i]);
  for (k = 0; k < N - 1; k++)
    for (i = 0; i < NU; i++) s->U[k * NU + i] += frac * (s->U[(k + 1) * NU + i] - s->U[k * NU + i]);
}

void rti_set_guess(void *h, const double *X, const double *U) {
  rti_t *s = (rti_t *)h;
  memcpy(s->X, X, sizeof(s->X));
  memcpy(s->U, U, sizeof(s->U));
  s->have_guess = 1;
}

void rti_get_guess(void *h, double *X, double *U) {
  rti_t *s = (rti_t *)h;
  memcpy(X, s->X, sizeof(s->X));
  memcpy(U, s->U, sizeof(s->U));
}

/* Reset the guess: every node at x0, every input at u_hover. */
void rti_reset(void *h, const double *x0, const double *u_hover) {
  rti_t *s = (rti_t *)h;
  int k;
  for (k = 0; k <= s->N; k++) memcpy(s->X + k * NX, x0, sizeof(double) * NX);
  for (k = 0; k < s->N; k++) memcpy(s->U + k * NU, u_hover, sizeof(double) * NU);
  s->have_guess = 1;
}

/* One control step. xref: (N+1) x NX row-major, uref: N x NU, p: NP (a_imu, Omega).
 * out: u0 (NU). stats: [status, qp_iters, time_s, res_stat, res_eq, res_ineq, res_comp,
 * n_active_u0, n_active_any, max_step, retries so far].
 * Returns 0 on success; otherwise the guess is the shifted previous solution and u0 its first
 * input (the caller decides what to apply). */
int rti_step(void *h, const double *x0, const double *xref, const double *uref, const double *p,
             double frac, int n_sqp, double *out, double *stats) {
  rti_t *s = (rti_t *)h;
  int N = s->N, k, i, it, status = 0, iters = 0, total_iters = 0;
  double t0 = now_s(), max_step = 0.0;
  shift_guess(s, frac);
  memcpy(s->Xs, s->X, sizeof(s->X));
  memcpy(s->Us, s->U, sizeof(s->U));
  memcpy(s->X, x0, sizeof(double) * NX);
  for (k = 0; k < N; k++) memcpy(s->P + k * NP, p, sizeof(double) * NP);

  for (it = 0; it < n_sqp; it++) {
    s->arg[0] = s->X; s->arg[1] = s->U; s->arg[2] = s->P;
    s->res[0] = s->Xn; s->res[1] = s->A; s->res[2] = s->B;
    if (coni_lin(s->arg, s->res, s->iw, s->w, 0) != 0) { status = 10; break; }
    for (k = 0; k < N; k++) {
      const double *xk = s->X + k * NX, *uk = s->U + k * NU, *ur = uref + k * NU;
      for (i = 0; i < NX; i++) s->b[i] = s->Xn[k * NX + i] - s->X[(k + 1) * NX + i];
      if (k > 0) d_ocp_qp_set_A(k, s->A + k * NX * NX, &s->qp);
      d_ocp_qp_set_B(k, s->B + k * NX * NU, &s->qp);
      d_ocp_qp_set_b(k, s->b, &s->qp);
      for (i = 0; i < NU; i++) {
        s->r[i] = s->Rd[i] * (uk[i] - ur[i]);
        s->lbu[i] = s->umin[i] - uk[i];
        s->ubu[i] = s->umax[i] - uk[i];
      }
      d_ocp_qp_set_r(k, s->r, &s->qp);
      d_ocp_qp_set_lbu(k, s->lbu, &s->qp);
      d_ocp_qp_set_ubu(k, s->ubu, &s->qp);
      if (k > 0) {
        state_gradient(s, xk, xref + k * NX, s->q);
        d_ocp_qp_set_q(k, s->q, &s->qp);
      }
    }
    state_gradient(s, s->X + N * NX, xref + N * NX, s->q);
    d_ocp_qp_set_q(N, s->q, &s->qp);
    d_ocp_qp_ipm_solve(&s->qp, &s->sol, &s->ipm_arg, &s->ws);
    d_ocp_qp_ipm_get_status(&s->ws, &status);
    d_ocp_qp_ipm_get_iter(&s->ws, &iters);
    total_iters += iters;
    if (status != 0 && s->has_retry) {
      s->retries++;
      d_ocp_qp_ipm_solve(&s->qp, &s->sol, &s->ipm_arg2, &s->ws2);
      d_ocp_qp_ipm_get_status(&s->ws2, &status);
      d_ocp_qp_ipm_get_iter(&s->ws2, &iters);
      total_iters += iters;
    }
    if (status != 0) break;
    max_step = 0.0;
    for (k = 0; k < N; k++) {
      d_ocp_qp_sol_get_u(k, &s->sol, s->du);
      for (i = 0; i < NU; i++) {
        if (!isfinite(s->du[i])) status = 3;
        s->U[k * NU + i] += s->du[i];
        if (fabs(s->du[i]) > max_step) max_step = fabs(s->du[i]);
      }
    }
    for (k = 1; k <= N; k++) {
      d_ocp_qp_sol_get_x(k, &s->sol, s->dx);
      for (i = 0; i < NX; i++) {
        if (!isfinite(s->dx[i])) status = 3;
        s->X[k * NX + i] += s->dx[i];
      }
    }
    if (status != 0) break;
  }
  if (status != 0) { /* fall back to the shifted previous solution */
    memcpy(s->X, s->Xs, sizeof(s->X));
    memcpy(s->U, s->Us, sizeof(s->U));
  }
  memcpy(out, s->U, sizeof(double) * NU);
  {
    int act0 = 0, any = 0;
    for (k = 0; k < N; k++)
      for (i = 0; i < NU; i++) {
        double u = s->U[k * NU + i], tol = 1e-4 * (1.0 + fabs(s->umax[i]));
        int a = (u <= s->umin[i] + tol) || (u >= s->umax[i] - tol);
        if (a) { any = 1; if (k == 0) act0 = 1; }
      }
    stats[7] = act0;
    stats[8] = any;
  }
  stats[0] = status;
  stats[1] = total_iters;
  stats[2] = now_s() - t0;
  d_ocp_qp_ipm_get_max_res_stat(&s->ws, stats + 3);
  d_ocp_qp_ipm_get_max_res_eq(&s->ws, stats + 4);
  d_ocp_qp_ipm_get_max_res_ineq(&s->ws, stats + 5);
  d_ocp_qp_ipm_get_max_res_comp(&s->ws, stats + 6);
  stats[9] = max_step;
  stats[10] = s->retries;
  return status;
}

/* Back to the shifted previous solution (after a step the caller could not use). */
void rti_revert(void *h) {
  rti_t *s = (rti_t *)h;
  memcpy(s->X, s->Xs, sizeof(s->X));
  memcpy(s->U, s->Us, sizeof(s->U));
}
