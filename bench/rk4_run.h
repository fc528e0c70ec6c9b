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
 *   LEG_PART_LOCKSTEP  <MODEL>_run_lockstep: LANES runs per thread stepped in lock-step, the state kept
 *                      as struct-of-arrays Y[i][lane] so that gcc vectorises the RK4 step, the right-hand
 *                      side (sin/cos through glibc's libmvec) and the stop constraints across runs; when a
 *                      lane's run stops (rare) its stop is located by the scalar code and the lane is
 *                      refilled with the next case (taken in input order from a counter the threads share),
 *                      the others go on. One set of lanes per OpenMP thread.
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

/* Right-hand side of every lane: the same body, indexed [component][lane]; sin and cos of a whole
 * vector at once through libmvec (_ZGVeN8v_sin, _ZGVeN8v_cos with AVX-512). */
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

/* The vector state of one thread's lanes: current (Y, K1, AUX, G) and after the step (YN, K1N, AUXN, GN). */
typedef struct {
    double Y[NS][LANES], K1[NS][LANES], AUX[3][LANES], G[NCON][LANES];
    double YN[NS][LANES], K1N[NS][LANES], AUXN[3][LANES], GN[NCON][LANES];
    double K2[NS][LANES], K3[NS][LANES], K4[NS][LANES], TMP[NS][LANES], AUXT[3][LANES];
    double P[NP][LANES], TAU[NT][LANES], TF[LANES], X0[LANES], Y0[LANES];
    long CASE[LANES], STEP[LANES], FIRED[LANES];
} FN(lanes_t);

/* Lane l takes the next case from *next (shared by the threads); a case stopped at its start is written
 * at once and the next one taken. With no case left the lane idles (CASE = -1). Returns 1 if it got one. */
static int FN(fill)(FN(lanes_t) *L, int l, long n, long *next, const double *y0s, const double *ps,
                    const double *taus, const double *t_fs, const double *stops, double *y_ends, double *outs)
{
    for (;;) {
        long r;
#pragma omp atomic capture
        r = (*next)++;
        if (r >= n) {
            L->CASE[l] = -1;
            return 0;
        }
        double y[NS], k1[NS], aux[3], g[NCON];
        for (int i = 0; i < NS; i++) y[i] = y0s[r * NS + i];
        FN(rhs1)(y, ps + r * NP, taus + r * NT, k1, aux);
        FN(con)(y, aux, stops, t_fs[r], g);
        int reason = 0;
        for (int c = 0; c < NCON; c++)
            if (g[c] <= 0.0) { reason = c + 1; break; }
        if (reason) {
            for (int i = 0; i < NS; i++) y_ends[r * NS + i] = y[i];
            FN(write_out)(outs + r * 9, reason, 0.0, aux[1], aux[2], aux, 0);
            continue;
        }
        for (int i = 0; i < NS; i++) { L->Y[i][l] = y[i]; L->K1[i][l] = k1[i]; }
        for (int i = 0; i < 3; i++) L->AUX[i][l] = aux[i];
        for (int c = 0; c < NCON; c++) L->G[c][l] = g[c];
        for (int i = 0; i < NP; i++) L->P[i][l] = ps[r * NP + i];
        for (int i = 0; i < NT; i++) L->TAU[i][l] = taus[r * NT + i];
        L->TF[l] = t_fs[r];
        L->X0[l] = aux[1];
        L->Y0[l] = aux[2];
        L->CASE[l] = r;
        L->STEP[l] = 0;
        return 1;
    }
}

/* One thread's LANES lanes, each refilled with the next case as its run stops, until no case is left.
 * Per step: RK4 of all lanes and the stop constraints of all lanes, vectorised; only when a lane has
 * stopped (or reached t_max) the scalar code locates its stop inside the step, writes its result and
 * refills it. Returns the vector steps taken (lane utilisation = run steps / (LANES * vector steps)). */
static long FN(lanes)(long n, long *next, const double *y0s, const double *ps, const double *taus,
                      const double *t_fs, const double *stops, double h, double t_max, double *y_ends,
                      double *outs)
{
    FN(lanes_t) L_, *L = &L_;
    int nactive = 0;
    for (int l = 0; l < LANES; l++) {
        for (int i = 0; i < NS; i++) { L->Y[i][l] = 0.0; L->K1[i][l] = 0.0; }
        for (int i = 0; i < 3; i++) L->AUX[i][l] = 0.0;
        for (int i = 0; i < NP; i++) L->P[i][l] = 1.0;
        for (int i = 0; i < NT; i++) L->TAU[i][l] = 0.0;
        L->TF[l] = 0.0;
        nactive += FN(fill)(L, l, n, next, y0s, ps, taus, t_fs, stops, y_ends, outs);
    }
    /* an idle lane computes a copy of an active one (finite, unused) */
    for (int l = 0; l < LANES; l++) {
        if (L->CASE[l] >= 0) continue;
        for (int m = 0; m < LANES; m++) {
            if (L->CASE[m] < 0) continue;
            for (int i = 0; i < NS; i++) { L->Y[i][l] = L->Y[i][m]; L->K1[i][l] = L->K1[i][m]; }
            for (int i = 0; i < NP; i++) L->P[i][l] = L->P[i][m];
            for (int i = 0; i < NT; i++) L->TAU[i][l] = L->TAU[i][m];
            L->TF[l] = L->TF[m];
            break;
        }
    }
    const long nmax = (long)ceil(t_max / h);
    const double hh = 0.5 * h, h6 = h / 6.0;
    const double tmax_stop = stops[2 * NJ];
    long vsteps = 0;
    while (nactive > 0) {
        vsteps++;
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) L->TMP[i][l] = L->Y[i][l] + hh * L->K1[i][l];
        FN(rhs_lanes)(L->TMP, L->P, L->TAU, L->K2, L->AUXT);
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) L->TMP[i][l] = L->Y[i][l] + hh * L->K2[i][l];
        FN(rhs_lanes)(L->TMP, L->P, L->TAU, L->K3, L->AUXT);
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) L->TMP[i][l] = L->Y[i][l] + h * L->K3[i][l];
        FN(rhs_lanes)(L->TMP, L->P, L->TAU, L->K4, L->AUXT);
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++)
                L->YN[i][l] = L->Y[i][l] + h6 * (L->K1[i][l] + 2.0 * L->K2[i][l] + 2.0 * L->K3[i][l] + L->K4[i][l]);
        FN(rhs_lanes)(L->YN, L->P, L->TAU, L->K1N, L->AUXN);
        /* stop constraints of every lane, vectorised (the order of con()) */
        long any = 0;
#pragma omp simd reduction(|:any)
        for (int l = 0; l < LANES; l++) {
            long f = 0;
            for (int j = 0; j < NJ; j++) {
                L->GN[2 * j][l] = L->YN[j][l] - stops[2 * j];
                L->GN[2 * j + 1][l] = stops[2 * j + 1] - L->YN[j][l];
            }
            L->GN[2 * NJ][l] = L->AUXN[2][l] - tmax_stop;
#if FRICTION
            L->GN[2 * NJ + 1][l] = L->TF[l] - L->AUXN[0][l];
            L->GN[2 * NJ + 2][l] = L->TF[l] + L->AUXN[0][l];
#endif
            for (int c = 0; c < NCON; c++) f |= L->GN[c][l] <= 0.0;
            f |= L->STEP[l] + 1 >= nmax;
            f &= L->CASE[l] >= 0;
            L->FIRED[l] = f;
            any |= f;
        }
        if (any) {
            for (int l = 0; l < LANES; l++) {
                if (!L->FIRED[l]) continue;
                double y[NS], k1[NS], g[NCON], yn[NS], k1n[NS], auxn[3], gn[NCON], p[NP], tau[NT];
                for (int i = 0; i < NS; i++) { y[i] = L->Y[i][l]; k1[i] = L->K1[i][l]; yn[i] = L->YN[i][l];
                                               k1n[i] = L->K1N[i][l]; }
                for (int i = 0; i < 3; i++) auxn[i] = L->AUXN[i][l];
                for (int c = 0; c < NCON; c++) { g[c] = L->G[c][l]; gn[c] = L->GN[c][l]; }
                for (int i = 0; i < NP; i++) p[i] = L->P[i][l];
                for (int i = 0; i < NT; i++) tau[i] = L->TAU[i][l];
                double best;
                const int hit = FN(stop)(y, k1, g, gn, h, p, tau, L->TF[l], stops, yn, k1n, auxn, &best);
                const long r = L->CASE[l], step = L->STEP[l];
                for (int i = 0; i < NS; i++) y_ends[r * NS + i] = yn[i];
                if (hit >= 0)
                    FN(write_out)(outs + r * 9, hit + 1, (double)step * h + best, L->X0[l], L->Y0[l], auxn, step + 1);
                else           /* ran to t_max */
                    FN(write_out)(outs + r * 9, NCON + 1, (double)(step + 1) * h, L->X0[l], L->Y0[l], auxn, step + 1);
                if (FN(fill)(L, l, n, next, y0s, ps, taus, t_fs, stops, y_ends, outs)) {
                    /* the new case's start goes where the advance below reads from */
                    for (int i = 0; i < NS; i++) { L->YN[i][l] = L->Y[i][l]; L->K1N[i][l] = L->K1[i][l]; }
                    for (int i = 0; i < 3; i++) L->AUXN[i][l] = L->AUX[i][l];
                    for (int c = 0; c < NCON; c++) L->GN[c][l] = L->G[c][l];
                    L->STEP[l] = -1;
                } else {
                    nactive--;
                }
            }
        }
        /* advance every lane (an idle lane keeps computing its last, finite state) */
        for (int i = 0; i < NS; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) { L->Y[i][l] = L->YN[i][l]; L->K1[i][l] = L->K1N[i][l]; }
        for (int i = 0; i < 3; i++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) L->AUX[i][l] = L->AUXN[i][l];
        for (int c = 0; c < NCON; c++)
#pragma omp simd
            for (int l = 0; l < LANES; l++) L->G[c][l] = L->GN[c][l];
#pragma omp simd
        for (int l = 0; l < LANES; l++) L->STEP[l] += 1;
    }
    return vsteps;
}

/* n runs on nthreads threads, LANES lanes per thread in lock-step, every lane refilled with the next case
 * (in input order, shared by the threads) when its run stops. Returns the vector steps of all threads. */
long FN(run_lockstep)(long n, const double *y0s, const double *ps, const double *taus, const double *t_fs,
                      const double *stops, double h, double t_max, double *y_ends, double *outs, int nthreads)
{
    long next = 0, vsteps = 0;
#ifdef _OPENMP
#pragma omp parallel num_threads(nthreads) reduction(+:vsteps)
#else
    (void)nthreads;
#endif
    vsteps += FN(lanes)(n, &next, y0s, ps, taus, t_fs, stops, h, t_max, y_ends, outs);
    return vsteps;
}

#endif /* LEG_PART_LOCKSTEP */

#undef NS
#undef NCON
#undef FN
