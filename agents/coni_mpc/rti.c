/* Real-time iteration for CoNi-MPC: Gauss-Newton SQP steps on the multiple-shooting OCP.
 *
 * The linearisation is CasADi-generated code (coni_lin.c, from agents/coni_mpc/ocp.py); the QP
 * is solved by HPIPM's structure-exploiting interior point (OCP form, Riccati recursion) as
 * shipped inside the casadi wheel. x0 is eliminated: stage 0 has no state variable, so the QP
 * variables are w = [u0, x1, u1, ..., xN] in delta form around the current guess.
 *
 * Most steps of a flight have no input bound active anywhere on the horizon; their QP is then an
 * equality-constrained LQ problem whose exact solution one Riccati recursion gives (riccati()
 * below, fixed sizes so the compiler unrolls and vectorises it). With riccati_first set, every
 * QP is solved so first; only when that solution violates a bound does HPIPM's interior point
 * solve it with the bounds. Both return the QP's optimum (the recursion exactly, HPIPM to its
 * tolerance), so the option changes speed, not the controller.
 *
 * One handle keeps the guess (X, U) between calls; rti_step() shifts it by a fraction of an
 * interval (interpolation, not a whole node), linearises, solves, updates and returns u0.
 * Every allocation happens in rti_create() and is checked there (NULL on failure, nothing
 * leaked); nothing allocates afterwards.
 *
 * Statuses, QP modes and the layout of the statistics array come from rti_status.h, which the
 * build generates from agents/coni_mpc/status.py (the one definition Python reads too).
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
#include "rti_status.h"

#ifndef NX
#error "NX (states) must be defined"
#endif
#ifndef CONI_N
#error "CONI_N (horizon intervals) must be defined"
#endif
#define NU 4
#define NP 6
#define NQ_START 6 /* quaternion components 6..9 of the state */

/* One interior-point solver: its options and workspace. */
typedef struct {
  void *arg_mem, *ws_mem;
  struct d_ocp_qp_ipm_arg arg;
  struct d_ocp_qp_ipm_ws ws;
} ipm_t;

typedef struct {
  int N;
  double X[(CONI_N + 1) * NX], U[CONI_N * NU];     /* current guess */
  double Xs[(CONI_N + 1) * NX], Us[CONI_N * NU];   /* shifted previous solution (fallback) */
  double P[CONI_N * NP];
  double Xn[CONI_N * NX], A[CONI_N * NX * NX], B[CONI_N * NX * NU];
  double Qd[NX], Rd[NU], umin[NU], umax[NU];
  /* the QP of the current SQP iteration, stage by stage (delta form) */
  double qb[CONI_N * NX], qq[(CONI_N + 1) * NX], qr[CONI_N * NU], qlb[CONI_N * NU],
      qub[CONI_N * NU];
  /* the Riccati recursion: feedback K_k (NU x NX, column-major), feed-forward, solution */
  double K[CONI_N * NU * NX], kff[CONI_N * NU], sdu[CONI_N * NU], sdx[(CONI_N + 1) * NX];
  int riccati_first;
  /* casadi work */
  const casadi_real *arg[64];
  casadi_real *res[64];
  casadi_int iw[1024];
  casadi_real *w;
  /* hpipm */
  void *dim_mem, *qp_mem, *sol_mem;
  struct d_ocp_qp_dim dim;
  struct d_ocp_qp qp;
  struct d_ocp_qp_sol sol;
  ipm_t ipm;     /* the fast mode */
  ipm_t retry;   /* a second, more robust mode for the rare QP the fast one does not finish */
  int has_retry;
  int retries;
} rti_t;

/* Cholesky factor (lower, in place) of the NU x NU column-major H; 0, or -1 if not positive
 * definite. */
static int chol_nu(double *H) {
  int i, j, k;
  for (j = 0; j < NU; j++) {
    double d = H[j + j * NU];
    for (k = 0; k < j; k++) d -= H[j + k * NU] * H[j + k * NU];
    if (!(d > 0.0)) return -1;
    d = sqrt(d);
    H[j + j * NU] = d;
    for (i = j + 1; i < NU; i++) {
      double v = H[i + j * NU];
      for (k = 0; k < j; k++) v -= H[i + k * NU] * H[j + k * NU];
      H[i + j * NU] = v / d;
    }
  }
  return 0;
}

/* Hinv = (L L^T)^-1 (column-major NU x NU) from the Cholesky factor L of chol_nu. */
static void chol_inverse_nu(const double *L, double *Hinv) {
  double Li[NU * NU]; /* L^-1, lower */
  int i, j, k;
  memset(Li, 0, sizeof(Li));
  for (j = 0; j < NU; j++) {
    Li[j + j * NU] = 1.0 / L[j + j * NU];
    for (i = j + 1; i < NU; i++) {
      double v = 0.0;
      for (k = j; k < i; k++) v -= L[i + k * NU] * Li[k + j * NU];
      Li[i + j * NU] = v / L[i + i * NU];
    }
  }
  for (j = 0; j < NU; j++)
    for (i = 0; i < NU; i++) {
      double v = 0.0;
      for (k = i > j ? i : j; k < NU; k++) v += Li[k + i * NU] * Li[k + j * NU];
      Hinv[i + j * NU] = v;
    }
}

/* The QP without its bounds, by the Riccati recursion:
 *   min sum_k 1/2 du_k' R du_k + r_k' du_k + sum_{k>=1} 1/2 dx_k' Q dx_k + q_k' dx_k
 *   s.t. dx_1 = B_0 du_0 + b_0, dx_{k+1} = A_k dx_k + B_k du_k + b_k (dx_0 = 0: x0 eliminated),
 * Q = diag(Qd), R = diag(Rd). Fills sdu, sdx. Returns 1 when every input lies within its
 * bounds (then this is the bounded QP's optimum too: no bound is active), 0 when one does not,
 * -1 when the recursion broke down (a Hessian not positive definite, a non-finite value). */
static int riccati(rti_t *s) {
  const int N = CONI_N;
  double P[NX * NX], p[NX], PA[NX * NX], PB[NX * NU], Pbp[NX], H[NU * NU], Hi[NU * NU], g[NU];
  int k, i, j, l;
  /* terminal cost */
  memset(P, 0, sizeof(P));
  for (i = 0; i < NX; i++) { P[i + i * NX] = s->Qd[i]; p[i] = s->qq[N * NX + i]; }
  for (k = N - 1; k >= 0; k--) {
    const double *A = s->A + k * NX * NX, *B = s->B + k * NX * NU, *b = s->qb + k * NX;
    double *K = s->K + k * NU * NX, *kf = s->kff + k * NU;
    /* PB = P B, Pbp = P b + p */
    for (j = 0; j < NU; j++)
      for (i = 0; i < NX; i++) {
        double v = 0.0;
        for (l = 0; l < NX; l++) v += P[i + l * NX] * B[l + j * NX];
        PB[i + j * NX] = v;
      }
    for (i = 0; i < NX; i++) {
      double v = p[i];
      for (l = 0; l < NX; l++) v += P[i + l * NX] * b[l];
      Pbp[i] = v;
    }
    /* H = R + B' P B, g = r + B' (P b + p) */
    for (j = 0; j < NU; j++) {
      for (i = 0; i < NU; i++) {
        double v = i == j ? s->Rd[i] : 0.0;
        for (l = 0; l < NX; l++) v += B[l + i * NX] * PB[l + j * NX];
        H[i + j * NU] = v;
      }
      {
        double v = s->qr[k * NU + j];
        for (l = 0; l < NX; l++) v += B[l + j * NX] * Pbp[l];
        g[j] = v;
      }
    }
    if (chol_nu(H) != 0) return -1;
    chol_inverse_nu(H, Hi);
    for (i = 0; i < NU; i++) {
      double v = 0.0;
      for (l = 0; l < NU; l++) v -= Hi[i + l * NU] * g[l];
      kf[i] = v;
    }
    if (k == 0) break; /* stage 0 has no state: only its feed-forward is needed */
    /* PA = P A */
    for (j = 0; j < NX; j++)
      for (i = 0; i < NX; i++) {
        double v = 0.0;
        for (l = 0; l < NX; l++) v += P[i + l * NX] * A[l + j * NX];
        PA[i + j * NX] = v;
      }
    {
      double Pn[NX * NX], pn[NX], GK[NU * NX];
      /* G = B' P A; K = -H^-1 G */
      for (j = 0; j < NX; j++) {
        for (i = 0; i < NU; i++) {
          double v = 0.0;
          for (l = 0; l < NX; l++) v += B[l + i * NX] * PA[l + j * NX];
          GK[i + j * NU] = v;
        }
        for (i = 0; i < NU; i++) {
          double v = 0.0;
          for (l = 0; l < NU; l++) v -= Hi[i + l * NU] * GK[l + j * NU];
          K[i + j * NU] = v;
        }
      }
      /* P <- Q + A' P A + G' K (= Q + A'PA - G' H^-1 G); p <- q + A' (P b + p) + G' kff */
      for (j = 0; j < NX; j++)
        for (i = j; i < NX; i++) {
          double v = 0.0;
          for (l = 0; l < NX; l++) v += A[l + i * NX] * PA[l + j * NX];
          for (l = 0; l < NU; l++) v += GK[l + i * NU] * K[l + j * NU];
          if (i == j) v += s->Qd[i];
          Pn[i + j * NX] = v;
          Pn[j + i * NX] = v;
        }
      for (i = 0; i < NX; i++) {
        double v = s->qq[k * NX + i];
        for (l = 0; l < NX; l++) v += A[l + i * NX] * Pbp[l];
        for (l = 0; l < NU; l++) v += GK[l + i * NU] * kf[l];
        pn[i] = v;
      }
      memcpy(P, Pn, sizeof(P));
      memcpy(p, pn, sizeof(p));
    }
  }
  /* forward: dx_1 = B_0 du_0 + b_0, du_k = K_k dx_k + kff_k */
  {
    int inside = 1;
    memset(s->sdx, 0, sizeof(double) * NX);
    for (k = 0; k < N; k++) {
      const double *A = s->A + k * NX * NX, *B = s->B + k * NX * NU, *b = s->qb + k * NX;
      const double *xk = s->sdx + k * NX;
      double *du = s->sdu + k * NU, *xn = s->sdx + (k + 1) * NX;
      for (i = 0; i < NU; i++) {
        double v = s->kff[k * NU + i];
        if (k > 0)
          for (l = 0; l < NX; l++) v += s->K[k * NU * NX + i + l * NU] * xk[l];
        if (!isfinite(v)) return -1;
        du[i] = v;
        if (v < s->qlb[k * NU + i] || v > s->qub[k * NU + i]) inside = 0;
      }
      for (i = 0; i < NX; i++) {
        double v = b[i];
        if (k > 0)
          for (l = 0; l < NX; l++) v += A[i + l * NX] * xk[l];
        for (l = 0; l < NU; l++) v += B[i + l * NX] * du[l];
        if (!isfinite(v)) return -1;
        xn[i] = v;
      }
    }
    return inside;
  }
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* 64-byte aligned, zeroed; NULL on failure. */
static void *amalloc(size_t n) {
  void *p = NULL;
  if (posix_memalign(&p, 64, n + 64) != 0) return NULL;
  memset(p, 0, n + 64);
  return p;
}

void rti_free(void *h) {
  rti_t *s = (rti_t *)h;
  if (!s) return;
  free(s->dim_mem); free(s->qp_mem); free(s->sol_mem);
  free(s->ipm.arg_mem); free(s->ipm.ws_mem);
  free(s->retry.arg_mem); free(s->retry.ws_mem);
  free(s->w);
  free(s);
}

/* The one IPM set-up, for the fast and the retry solver alike: mode defaults, then the
 * options. mu0 <= 0 keeps the mode's default barrier parameter. Returns 0, or -1 when an
 * allocation fails. */
static int ipm_setup(rti_t *s, ipm_t *ipm, int mode, int iter_max, double tol, int warm_start,
                     double mu0) {
  ipm->arg_mem = amalloc(d_ocp_qp_ipm_arg_memsize(&s->dim));
  if (!ipm->arg_mem) return -1;
  d_ocp_qp_ipm_arg_create(&s->dim, &ipm->arg, ipm->arg_mem);
  d_ocp_qp_ipm_arg_set_default((enum hpipm_mode)mode, &ipm->arg);
  d_ocp_qp_ipm_arg_set_warm_start(&warm_start, &ipm->arg);
  if (mu0 > 0.0) d_ocp_qp_ipm_arg_set_mu0(&mu0, &ipm->arg);
  d_ocp_qp_ipm_arg_set_iter_max(&iter_max, &ipm->arg);
  d_ocp_qp_ipm_arg_set_tol_stat(&tol, &ipm->arg);
  d_ocp_qp_ipm_arg_set_tol_eq(&tol, &ipm->arg);
  d_ocp_qp_ipm_arg_set_tol_ineq(&tol, &ipm->arg);
  d_ocp_qp_ipm_arg_set_tol_comp(&tol, &ipm->arg);
  ipm->ws_mem = amalloc(d_ocp_qp_ipm_ws_memsize(&s->dim, &ipm->arg));
  if (!ipm->ws_mem) return -1;
  d_ocp_qp_ipm_ws_create(&s->dim, &ipm->arg, &ipm->ws, ipm->ws_mem);
  return 0;
}

/* A solver handle, or NULL (allocation failed, bad mode, or the generated code needs more
 * work space than the handle has). retry_mode < 0: no retry. */
void *rti_create(const double *Qd, const double *Rd, const double *umin, const double *umax,
                 int iter_max, double tol, int mode, int warm_start, double mu0,
                 int retry_mode, int retry_iter_max, int riccati_first) {
  int N = CONI_N, k;
  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  if (mode < RTI_MODE_SPEED_ABS || mode > RTI_MODE_ROBUST || retry_mode > RTI_MODE_ROBUST ||
      iter_max < 1 || (retry_mode >= 0 && retry_iter_max < 1) || !(tol > 0.0))
    return NULL;
  rti_t *s = (rti_t *)calloc(1, sizeof(rti_t));
  if (!s) return NULL;
  s->N = N;
  s->riccati_first = riccati_first != 0;
  memcpy(s->Qd, Qd, sizeof(double) * NX);
  memcpy(s->Rd, Rd, sizeof(double) * NU);
  memcpy(s->umin, umin, sizeof(double) * NU);
  memcpy(s->umax, umax, sizeof(double) * NU);

  coni_lin_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  if (sz_arg > 64 || sz_res > 64 || sz_iw > 1024) goto fail;
  s->w = (casadi_real *)calloc(sz_w + 1, sizeof(casadi_real));
  if (!s->w) goto fail;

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
  if (!s->dim_mem) goto fail;
  d_ocp_qp_dim_create(N, &s->dim, s->dim_mem);
  d_ocp_qp_dim_set_all(nx, nu, nbx, nbu, ng, ns, &s->dim);
  s->qp_mem = amalloc(d_ocp_qp_memsize(&s->dim));
  if (!s->qp_mem) goto fail;
  d_ocp_qp_create(&s->dim, &s->qp, s->qp_mem);
  s->sol_mem = amalloc(d_ocp_qp_sol_memsize(&s->dim));
  if (!s->sol_mem) goto fail;
  d_ocp_qp_sol_create(&s->dim, &s->sol, s->sol_mem);
  if (ipm_setup(s, &s->ipm, mode, iter_max, tol, warm_start, mu0) != 0) goto fail;
  if (retry_mode >= 0) {
    s->has_retry = 1;
    if (ipm_setup(s, &s->retry, retry_mode, retry_iter_max, tol, 0, 0.0) != 0) goto fail;
  }

  /* constant parts: diagonal Gauss-Newton Hessian, bound indices */
  {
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
  }
  return s;
fail:
  rti_free(s);
  return NULL;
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
}

/* One control step. xref: (N+1) x NX row-major, uref: N x NU, p: NP (a_imu, Omega).
 * out: u0 (NU). stats: RTI_N_STATS doubles at the RTI_STAT_* indices (SolverStats in
 * agents/coni_mpc/status.py documents each).
 * Returns RTI_OK on success; otherwise the guess is the shifted previous solution and u0 its
 * first input (the caller decides what to apply). */
int rti_step(void *h, const double *x0, const double *xref, const double *uref, const double *p,
             double frac, int n_sqp, double *out, double *stats) {
  rti_t *s = (rti_t *)h;
  int N = s->N, k, i, it, status = RTI_OK, iters = 0, total_iters = 0, unbounded, n_riccati = 0;
  double t0 = now_s(), max_step = 0.0;
  struct d_ocp_qp_ipm_ws *used = NULL; /* the workspace whose solution was taken */
  shift_guess(s, frac);
  memcpy(s->Xs, s->X, sizeof(s->X));
  memcpy(s->Us, s->U, sizeof(s->U));
  memcpy(s->X, x0, sizeof(double) * NX);
  for (k = 0; k < N; k++) memcpy(s->P + k * NP, p, sizeof(double) * NP);

  for (it = 0; it < n_sqp; it++) {
    s->arg[0] = s->X; s->arg[1] = s->U; s->arg[2] = s->P;
    s->res[0] = s->Xn; s->res[1] = s->A; s->res[2] = s->B;
    if (coni_lin(s->arg, s->res, s->iw, s->w, 0) != 0) { status = RTI_MODEL_EVAL; break; }
    /* the QP's vectors, stage by stage */
    for (k = 0; k < N; k++) {
      const double *uk = s->U + k * NU, *ur = uref + k * NU;
      for (i = 0; i < NX; i++) s->qb[k * NX + i] = s->Xn[k * NX + i] - s->X[(k + 1) * NX + i];
      for (i = 0; i < NU; i++) {
        s->qr[k * NU + i] = s->Rd[i] * (uk[i] - ur[i]);
        s->qlb[k * NU + i] = s->umin[i] - uk[i];
        s->qub[k * NU + i] = s->umax[i] - uk[i];
      }
    }
    for (k = 1; k <= N; k++) state_gradient(s, s->X + k * NX, xref + k * NX, s->qq + k * NX);
    unbounded = s->riccati_first ? riccati(s) : 0;
    if (unbounded == 1) { /* no bound active: the recursion's solution is the QP's optimum */
      status = RTI_OK;
      used = NULL;
      n_riccati++;
    } else {
      for (k = 0; k < N; k++) {
        if (k > 0) d_ocp_qp_set_A(k, s->A + k * NX * NX, &s->qp);
        d_ocp_qp_set_B(k, s->B + k * NX * NU, &s->qp);
        d_ocp_qp_set_b(k, s->qb + k * NX, &s->qp);
        d_ocp_qp_set_r(k, s->qr + k * NU, &s->qp);
        d_ocp_qp_set_lbu(k, s->qlb + k * NU, &s->qp);
        d_ocp_qp_set_ubu(k, s->qub + k * NU, &s->qp);
        if (k > 0) d_ocp_qp_set_q(k, s->qq + k * NX, &s->qp);
      }
      d_ocp_qp_set_q(N, s->qq + N * NX, &s->qp);
      used = &s->ipm.ws;
      d_ocp_qp_ipm_solve(&s->qp, &s->sol, &s->ipm.arg, used);
      d_ocp_qp_ipm_get_status(used, &status);
      d_ocp_qp_ipm_get_iter(used, &iters);
      total_iters += iters;
      if (status != RTI_OK && s->has_retry) {
        s->retries++;
        used = &s->retry.ws; /* the solution (and its residuals) now come from the retry */
        d_ocp_qp_ipm_solve(&s->qp, &s->sol, &s->retry.arg, used);
        d_ocp_qp_ipm_get_status(used, &status);
        d_ocp_qp_ipm_get_iter(used, &iters);
        total_iters += iters;
      }
      if (status == RTI_OK) {
        for (k = 0; k < N; k++) d_ocp_qp_sol_get_u(k, &s->sol, s->sdu + k * NU);
        for (k = 1; k <= N; k++) d_ocp_qp_sol_get_x(k, &s->sol, s->sdx + k * NX);
      }
    }
    if (status != RTI_OK) break;
    max_step = 0.0;
    for (k = 0; k < N; k++)
      for (i = 0; i < NU; i++) {
        double du = s->sdu[k * NU + i];
        if (!isfinite(du)) status = RTI_QP_NAN;
        s->U[k * NU + i] += du;
        if (fabs(du) > max_step) max_step = fabs(du);
      }
    for (k = 1; k <= N; k++)
      for (i = 0; i < NX; i++) {
        double dx = s->sdx[k * NX + i];
        if (!isfinite(dx)) status = RTI_QP_NAN;
        s->X[k * NX + i] += dx;
      }
    if (status != RTI_OK) break;
  }
  if (status != RTI_OK) { /* fall back to the shifted previous solution */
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
    stats[RTI_STAT_ACTIVE_U0] = act0;
    stats[RTI_STAT_ACTIVE_ANY] = any;
  }
  stats[RTI_STAT_STATUS] = status;
  stats[RTI_STAT_QP_ITERATIONS] = total_iters;
  stats[RTI_STAT_SOLVE_TIME_S] = now_s() - t0;
  if (used) {
    d_ocp_qp_ipm_get_max_res_stat(used, stats + RTI_STAT_RES_STAT);
    d_ocp_qp_ipm_get_max_res_eq(used, stats + RTI_STAT_RES_EQ);
    d_ocp_qp_ipm_get_max_res_ineq(used, stats + RTI_STAT_RES_INEQ);
    d_ocp_qp_ipm_get_max_res_comp(used, stats + RTI_STAT_RES_COMP);
  } else {
    stats[RTI_STAT_RES_STAT] = stats[RTI_STAT_RES_EQ] = stats[RTI_STAT_RES_INEQ] =
        stats[RTI_STAT_RES_COMP] = 0.0;
  }
  stats[RTI_STAT_MAX_STEP] = max_step;
  stats[RTI_STAT_QP_RETRIES] = s->retries;
  stats[RTI_STAT_RICCATI] = n_riccati;
  return status;
}

/* Back to the shifted previous solution (after a step the caller could not use). */
void rti_revert(void *h) {
  rti_t *s = (rti_t *)h;
  memcpy(s->X, s->Xs, sizeof(s->X));
  memcpy(s->U, s->Us, sizeof(s->U));
}

/* Control steps of B handles in one call (the batched runner of sweeps and benchmarks).
 * Row b of each array belongs to handle h[b]: x0 (B, NX), xref (B, N+1, NX), uref (B, N, NU),
 * p (B, NP), all row-major and contiguous. mode[b]: RTI_BATCH_SKIP (nothing is done; out[b] is
 * the first input of the guess as it stands, the fallback), RTI_BATCH_FIRST (the first solve of
 * an episode: the guess reset to x0 and u_hover, no shift) or RTI_BATCH_NEXT (a later step:
 * shift by frac). out (B, NU), stats (B, RTI_N_STATS), status (B). Each row is exactly what
 * rti_reset()/rti_step() do for one handle, so a row does not depend on the others. The modes
 * (RTI_BATCH_*) come from rti_status.h, generated from BATCH_MODES in status.py. */
void rti_step_batch(void **h, int B, const int *mode, const double *x0, const double *xref,
                    const double *uref, const double *p, const double *u_hover, double frac,
                    int n_sqp, double *out, double *stats, int *status) {
  int b, N = CONI_N;
  for (b = 0; b < B; b++) {
    rti_t *s = (rti_t *)h[b];
    const double *xb = x0 + (size_t)b * NX;
    if (mode[b] == RTI_BATCH_SKIP) {
      memcpy(out + (size_t)b * NU, s->U, sizeof(double) * NU);
      continue;
    }
    if (mode[b] == RTI_BATCH_FIRST) rti_reset(s, xb, u_hover);
    status[b] = rti_step(s, xb, xref + (size_t)b * (N + 1) * NX, uref + (size_t)b * N * NU,
                         p + (size_t)b * NP, mode[b] == RTI_BATCH_FIRST ? 0.0 : frac, n_sqp,
                         out + (size_t)b * NU, stats + (size_t)b * RTI_N_STATS);
  }
}
