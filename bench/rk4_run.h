/* HAND-WRITTEN, FROZEN -- the RK4 run loop of the generated kernels, in C, for `make bench`.
 *
 * Included by leg_rk4.c once per model with these macros set:
 *   MODEL        name prefix of the exported functions (two_link, three_link_locked)
 *   RHS_FILE     the right-hand-side body (two_link_rhs.h ...)
 *   NJ, NP, NT   joints, parameters, torques;  NS = 2 NJ state size
 *   FRICTION     1 when the last two stop constraints are |hold torque| <= t_f (aux[0])
 *
 * The algorithm is the one of derive/templates/util.jinja (run_*, _rk4_*, _locate_*), statement for
 * statement: classical RK4 with a fixed step h from rest, the slope at the end of a step reused as the
 * next k1; after each step every stop constraint is evaluated and, when one has reached <= 0, its zero
 * is found inside the step by Illinois root finding on g_k(RK4(y, tau)) to 1e-14 s; the earliest
 * constraint wins. Outputs are OUT_FIELDS of the generated modules. No trajectory is recorded.
 *
 * Two builds of the same text (leg_rk4.c is compiled twice):
 *   LEG_PART_SCALAR    <MODEL>_rhs, <MODEL>_run_many: one run after another, scalar code.
 *   LEG_PART_LOCKSTEP  <MODEL>_run_lockstep: groups of LANES runs stepped in lock-step, the state kept
 *                      as struct-of-arrays Y[i][lane] so that gcc vectorises the right-hand side across
 *                      runs (sin/cos through glibc's libmvec); a run whose stop fires leaves the group
 *                      (its root finding is scalar), the others go on. Groups are spread over threads
 *                      with OpenMP when built with -fopenmp.
 */

#define NS (2 * NJ)
#define NCON (2 * NJ + 1 + 2 * FRICTION)
#define PASTE_(a, b) a##_##b
#define PASTE(a, b) PASTE_(a, b)
#define FN(name) PASTE(MODEL, name)

/* ---- one state: scalar right-hand side and constraints ----------------------------------------- */

static inline void FN(rhs1)(const double *restrict y, const double *restrict p, const double *restrict tau,
                            double *restrict dy, double *restrict aux)
{
#define Y_(i) y[i]
#define P_(i) p[i]
#define TAU_(i) tau[i]
#define DY_(i) dy[i]
#define AUX_(i) aux[i]
#include RHS_FILE
#undef Y_
#undef P_
#undef TAU_
#undef DY_
#undef AUX_
}

static inline void FN(con)(const double *restrict y, const double *restrict aux, const double *restrict stops,
                           double t_f, double *restrict g)
{
    for (int j = 0; j < NJ; j++) {
        g[2 * j] = y[j] - stops[2 * j];
        g[2 * j + 1] = stops[2 * j + 1] - y[j];
    }
    g[2 * NJ] = aux[2] - stops[2 * NJ];
#if FRICTION
    g[2 * NJ + 1] = t_f - aux[0];
    g[2 * NJ + 2] = t_f + aux[0];
#else
    (void)t_f;
#endif
}

/* One RK4 step of size h from y whose slope k1 is given; result in out; aux of the last stage. */
static inline void FN(rk4)(const double *restrict y, const double *restrict k1, double h,
                           const double *restrict p, const double *restrict tau,
                           double *restrict out, double *restrict aux)
{
    double k2[NS], k3[NS], k4[NS], tmp[NS];
    const double hh = 0.5 * h;
    for (int i = 0; i < NS; i++) tmp[i] = y[i] + hh * k1[i];
    FN(rhs1)(tmp, p, tau, k2, aux);
    for (int i = 0; i < NS; i++) tmp[i] = y[i] + hh * k2[i];
    FN(rhs1)(tmp, p, tau, k3, aux);
    for (int i = 0; i < NS; i++) tmp[i] = y[i] + h * k3[i];
    FN(rhs1)(tmp, p, tau, k4, aux);
    const double h6 = h / 6.0;
    for (int i = 0; i < NS; i++) out[i] = y[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/* Time in (0, h] at which constraint k reaches zero inside the step (Illinois, as _locate_*). */
static double FN(locate)(int k, const double *y, const double *k1, double h, double ga, double gb,
                         const double *p, const double *tau, double t_f, const double *stops)
{
    double a = 0.0, b = h, fa = ga, fb = gb;
    int side = 0;
    double ytmp[NS], kk[NS], aux[3], g[NCON];
    for (int it = 0; it < 200; it++) {
        if (b - a <= 1e-14) break;
        double c = (a * fb - b * fa) / (fb - fa);
        if (!(c > a && c < b)) c = 0.5 * (a + b);
        FN(rk4)(y, k1, c, p, tau, ytmp, aux);
        FN(rhs1)(ytmp, p, tau, kk, aux);
        FN(con)(ytmp, aux, stops, t_f, g);
        const double fc = g[k];
        if (fc <= 0.0) {
            b = c; fb = fc;
            if (side == -1) fa *= 0.5;
            side = -1;
        } else {
            a = c; fa = fc;
            if (side == 1) fb *= 0.5;
            side = 1;
        }
    }
    return b;
}

/* The stop of a step from y (slope k1, constraints g) to yn (constraints gn): -1 none, else the
 * constraint's index, with its time in *best; yn, k1n, auxn are then the state at the stop. */
static inline int FN(stop)(const double *y, const double *k1, const double *g, const double *gn, double h,
                           const double *p, const double *tau, double t_f, const double *stops,
                           double *yn, double *k1n, double *auxn, double *best_out)
{
    int hit = -1;
    double best = h;
    for (int c = 0; c < NCON; c++) {
        if (gn[c] <= 0.0) {
            const double tc = FN(locate)(c, y, k1, h, g[c], gn[c], p, tau, t_f, stops);
            if (hit < 0 || tc < best) { best = tc; hit = c; }
        }
    }
    if (hit >= 0 && best < h) {
        double auxt[3];
        FN(rk4)(y, k1, best, p, tau, yn, auxt);
        FN(rhs1)(yn, p, tau, k1n, auxn);
    }
    *best_out = best;
    return hit;
}

static inline void FN(write_out)(double *out, int reason, double t_end, double x0, double y0, const double *aux,
                                 long steps)
{
    out[0] = reason; out[1] = t_end; out[2] = x0; out[3] = y0; out[4] = aux[1]; out[5] = aux[2];
    out[6] = (double)steps; out[7] = 0.0; out[8] = aux[0];
}

#ifdef LEG_PART_SCALAR

/* One run (run_free / run_locked without trajectory): y_end[NS], out[9] = OUT_FIELDS. */
static void FN(run1)(const double *restrict y0, const double *restrict p, const double *restrict tau, double t_f,
                     const double *restrict stops, double h, double t_max, double *restrict y_end,
                     double *restrict out)
{
    double y[NS], yn[NS], k1[NS], k1n[NS], aux[3], auxn[3], auxt[3], g[NCON], gn[NCON];
    for (int i = 0; i < NS; i++) y[i] = y0[i];
    FN(rhs1)(y, p, tau, k1, aux);
    FN(con)(y, aux, stops, t_f, g);
    const double x_start = aux[1], y_start = aux[2];
    int reason = 0;
    for (int c = 0; c < NCON; c++)
        if (g[c] <= 0.0) { reason = c + 1; break; }
    double t_end = 0.0;
    long steps = 0;
    if (reason == 0) {
        const long nmax = (long)ceil(t_max / h);
        reason = NCON + 1;
        for (long step = 0; step < nmax; step++) {
            FN(rk4)(y, k1, h, p, tau, yn, auxt);
            FN(rhs1)(yn, p, tau, k1n, auxn);
            FN(con)(yn, auxn, stops, t_f, gn);
            double best;
            const int hit = FN(stop)(y, k1, g, gn, h, p, tau, t_f, stops, yn, k1n, auxn, &best);
            if (hit >= 0) {
                t_end = (double)step * h + best;
                reason = hit + 1;
                steps = step + 1;
                for (int i = 0; i < NS; i++) y[i] = yn[i];
                for (int i = 0; i < 3; i++) aux[i] = auxn[i];
                break;
            }
            for (int i = 0; i < NS; i++) { y[i] = yn[i]; k1[i] = k1n[i]; }
            for (int c = 0; c < NCON; c++) g[c] = gn[c];
            for (int i = 0; i < 3; i++) aux[i] = auxn[i];
            steps = step + 1;
            t_end = (double)steps * h;
        }
    }
    for (int i = 0; i < NS; i++) y_end[i] = y[i];
    FN(write_out)(out, reason, t_end, x_start, y_start, aux, steps);
}

/* dy/dt and aux of one state (for the bench's check against the generated kernel). */
void FN(rhs)(const double *y, const double *p, const double *tau, double *dy, double *aux)
{
    FN(rhs1)(y, p, tau, dy, aux);
}

/* n right-hand-side evaluations on a moving state; returns a checksum (per-evaluation cost). */
double FN(rhs_loop)(long n, const double *y0, const double *p, const double *tau)
{
    double y[NS], dy[NS], aux[3], acc = 0.0;
    for (int i = 0; i < NS; i++) y[i] = y0[i];
    for (long k = 0; k < n; k++) {
        FN(rhs1)(y, p, tau, dy, aux);
        for (int i = 0; i < NS; i++) y[i] += 1e-9 * dy[i];
        acc += aux[2];
    }
    return acc;
}

/* n runs one after another; row i of y0s (n x NS), ps (n x NP), taus (n x NT), t_fs (n). */
void FN(run_many)(long n, const double *y0s, const double *ps, const double *taus, const double *t_fs,
                  const double *stops, double h, double t_max, double *y_ends, double *outs)
{
    for (long i = 0; i < n; i++)
        FN(run1)(y0s + i * NS, ps + i * NP, taus + i * NT, t_fs[i], stops, h, t_max, y_ends + i * NS,
                 outs + i * 9);
}

#endif /* LEG_PART_SCALAR */

#ifdef LEG_PART_LOCKSTEP

/* Right-hand side of every lane of a group: the same body, indexed [component][lane]. */
static inline void FN(rhs_lanes)(const double Y[NS][LANES], const double P[NP][LANES], const double TAU[NT][LANES],
                                 double DY[NS][LANES], double AUX[3][LANES])
{
#pragma omp simd simdlen(LANES)
    for (int l = 0; l < LANES; l++) {
#define Y_(i) Y[i][l]
#define P_(i) P[i][l]
#define TAU_(i) TAU[i][l]
#define DY_(i) DY[i][l]
#define AUX_(i) AUX[i][l]
#include RHS_FILE
#undef Y_
#undef P_
#undef TAU_
#undef DY_
#undef AUX_
    }
}

static void FN(group)(long n0, int m, const double *y0s, const double *ps, const double *taus, const double *t_fs,
                      const double *stops, double h, double t_max, double *y_ends, double *outs)
{
    double Y[NS][LANES], YN[NS][LANES], K1[NS][LANES], K1N[NS][LANES], K2[NS][LANES], K3[NS][LANES],
        K4[NS][LANES], TMP[NS][LANES], AUX[3][LANES], AUXN[3][LANES], AUXT[3][LANES];
    double P[NP][LANES], TAU[NT][LANES], TF[LANES], G[NCON][LANES], X0[LANES], Y0[LANES];
    int active[LANES];
    int nactive = 0;
    /* lanes beyond m repeat the group's first run and are inactive from the start */
    for (int l = 0; l < LANES; l++) {
        const long r = n0 + (l < m ? l : 0);
        for (int i = 0; i < NS; i++) Y[i][l] = y0s[r * NS + i];
        for (int i = 0; i < NP; i++) P[i][l] = ps[r * NP + i];
        for (int i = 0; i < NT; i++) TAU[i][l] = taus[r * NT + i];
        TF[l] = t_fs[r];
    }
    FN(rhs_lanes)(Y, P, TAU, K1, AUX);
    for (int l = 0; l < LANES; l++) {
        double y[NS], aux[3], g[NCON];
        for (int i = 0; i < NS; i++) y[i] = Y[i][l];
        for (int i = 0; i < 3; i++) aux[i] = AUX[i][l];
        FN(con)(y, aux, stops, TF[l], g);
        for (int c = 0; c < NCON; c++) G[c][l] = g[c];
        X0[l] = aux[1];
        Y0[l] = aux[2];
        active[l] = 0;
        if (l >= m) continue;
        int reason = 0;
        for (int c = 0; c < NCON; c++)
            if (g[c] <= 0.0) { reason = c + 1; break; }
        if (reason) {
            for (int i = 0; i < NS; i++) y_ends[(n0 + l) * NS + i] = y[i];
            FN(write_out)(outs + (n0 + l) * 9, reason, 0.0, X0[l], Y0[l], aux, 0);
        } else {
            active[l] = 1;
            nactive++;
        }
    }
    const long nmax = (long)ceil(t_max / h);
    const double hh = 0.5 * h, h6 = h / 6.0;
    long step = 0;
    for (; step < nmax && nactive > 0; step++) {
        /* one RK4 step of every lane, vectorised across lanes */
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) TMP[i][l] = Y[i][l] + hh * K1[i][l];
        FN(rhs_lanes)(TMP, P, TAU, K2, AUXT);
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) TMP[i][l] = Y[i][l] + hh * K2[i][l];
        FN(rhs_lanes)(TMP, P, TAU, K3, AUXT);
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) TMP[i][l] = Y[i][l] + h * K3[i][l];
        FN(rhs_lanes)(TMP, P, TAU, K4, AUXT);
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++)
                YN[i][l] = Y[i][l] + h6 * (K1[i][l] + 2.0 * K2[i][l] + 2.0 * K3[i][l] + K4[i][l]);
        FN(rhs_lanes)(YN, P, TAU, K1N, AUXN);
        /* stops: scalar, per active lane */
        for (int l = 0; l < LANES; l++) {
            if (!active[l]) continue;
            double y[NS], k1[NS], g[NCON], yn[NS], k1n[NS], auxn[3], gn[NCON], p[NP], tau[NT];
            for (int i = 0; i < NS; i++) { yn[i] = YN[i][l]; }
            for (int i = 0; i < 3; i++) auxn[i] = AUXN[i][l];
            FN(con)(yn, auxn, stops, TF[l], gn);
            int fired = 0;
            for (int c = 0; c < NCON; c++) fired |= gn[c] <= 0.0;
            if (!fired) {
                for (int c = 0; c < NCON; c++) G[c][l] = gn[c];
                continue;
            }
            for (int i = 0; i < NS; i++) { y[i] = Y[i][l]; k1[i] = K1[i][l]; k1n[i] = K1N[i][l]; }
            for (int c = 0; c < NCON; c++) g[c] = G[c][l];
            for (int i = 0; i < NP; i++) p[i] = P[i][l];
            for (int i = 0; i < NT; i++) tau[i] = TAU[i][l];
            double best;
            const int hit = FN(stop)(y, k1, g, gn, h, p, tau, TF[l], stops, yn, k1n, auxn, &best);
            const long r = n0 + l;
            for (int i = 0; i < NS; i++) y_ends[r * NS + i] = yn[i];
            FN(write_out)(outs + r * 9, hit + 1, (double)step * h + best, X0[l], Y0[l], auxn, step + 1);
            active[l] = 0;
            nactive--;
        }
        /* advance the lanes still running (a stopped lane keeps its last state: finite, unused) */
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) {
                Y[i][l] = active[l] ? YN[i][l] : Y[i][l];
                K1[i][l] = active[l] ? K1N[i][l] : K1[i][l];
            }
        for (int i = 0; i < 3; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) AUX[i][l] = active[l] ? AUXN[i][l] : AUX[i][l];
    }
    for (int l = 0; l < LANES; l++) {
        if (!active[l]) continue;   /* ran to t_max: stop reason max_time */
        const long r = n0 + l;
        double aux[3];
        for (int i = 0; i < NS; i++) y_ends[r * NS + i] = Y[i][l];
        for (int i = 0; i < 3; i++) aux[i] = AUX[i][l];
        FN(write_out)(outs + r * 9, NCON + 1, (double)step * h, X0[l], Y0[l], aux, step);
    }
}

/* n runs in lock-step groups of LANES (in input order), groups spread over nthreads threads. */
void FN(run_lockstep)(long n, const double *y0s, const double *ps, const double *taus, const double *t_fs,
                      const double *stops, double h, double t_max, double *y_ends, double *outs, int nthreads)
{
    const long ngroups = (n + LANES - 1) / LANES;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
#else
    (void)nthreads;
#endif
    for (long gi = 0; gi < ngroups; gi++) {
        const long n0 = gi * LANES;
        const int m = (int)(n - n0 < LANES ? n - n0 : LANES);
        FN(group)(n0, m, y0s, ps, taus, t_fs, stops, h, t_max, y_ends, outs);
    }
}

#endif /* LEG_PART_LOCKSTEP */

#undef NS
#undef NCON
#undef FN
