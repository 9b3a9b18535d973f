/* The conversion model for lambda trains: brake percentage -> deceleration
 * step functions and build-up times (SUBSET-026 3.13.3, A.3.7-A.3.9,
 * docs/etcs.md section 2). Speed keys are m/s, each computed once by
 * bc_kmh_to_mps from the km/h of the SRS (docs/etcs.md 12 item 1). */
#include "etcs/conversion.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>

#include "physics/units.h"

/* SUBSET-026 3.13.3 (docs/etcs.md 2.1): the limits within which the conversion
 * model may replace braking models acquired as train data. */
#define V_MAX_TRAIN_KMH 200.0
#define LAMBDA_MIN_PCT 30.0
#define LAMBDA_MAX_PCT 250.0
#define L_MAX_PASSENGER_M 900.0
#define L_MAX_FREIGHT_M 1500.0
/* A.3.8/A.3.9: the coefficient rows split at this real train length. */
#define L_SPLIT_M 900.0
/* A.3.8/A.3.9: "L used" is max(L_MIN_USED_M, L_TRAIN) where the table says so. */
#define L_MIN_USED_M 400.0
/* A.3.7: lambda0 of the service model is min(lambda, 135). */
#define LAMBDA_SERVICE_MAX_PCT 135.0

/* The three brake positions of the conversion model (SUBSET-026 3.13.3,
 * A.3.8 / A.3.9 tables). */
static bool position_valid(bc_brake_position pos)
{
    return (int)pos >= (int)BC_BRAKE_POSITION_PASSENGER_P && pos <= BC_BRAKE_POSITION_FREIGHT_G;
}

/* SUBSET-026 3.13.3 (docs/etcs.md 2.1): L_max 900 m for passenger P, 1500 m for
 * freight in P or G. */
static double length_max_m(bc_brake_position pos)
{
    return pos == BC_BRAKE_POSITION_PASSENGER_P ? L_MAX_PASSENGER_M : L_MAX_FREIGHT_M;
}

/* SUBSET-026 3.13.3 (docs/etcs.md 2.1): 0 <= V_max <= 200 km/h,
 * 30 <= lambda <= 250 %, 0 <= L <= 900 m (passenger P) / 1500 m (freight).
 * Written as !(inside) so that NaN is rejected too. */
int bc_conversion_applicable(double lambda_pct, bc_brake_position pos, double length_m,
                             double max_speed_mps)
{
    if (!position_valid(pos))
        return -EDOM;
    if (!(max_speed_mps >= 0.0 && max_speed_mps <= bc_kmh_to_mps(V_MAX_TRAIN_KMH)))
        return -EDOM;
    if (!(lambda_pct >= LAMBDA_MIN_PCT && lambda_pct <= LAMBDA_MAX_PCT))
        return -EDOM;
    if (!(length_m >= 0.0 && length_m <= length_max_m(pos)))
        return -EDOM;
    return 0;
}

/* SUBSET-026 A.3.7: V_lim = 16.85 lambda0^0.428 km/h. */
double bc_conversion_v_lim_mps(double lambda0_pct)
{
    return bc_kmh_to_mps(16.85 * pow(lambda0_pct, 0.428));
}

/* SUBSET-026 A.3.7 coefficients of AD_n = a3 l^3 + a2 l^2 + a1 l + a0,
 * n = 1..5 (docs/etcs.md 2.2 table), and the km/h where steps 1..4 end. */
#define N_FIXED_STEPS 4
static const double ad_coef[N_FIXED_STEPS + 1][4] = {
    {-6.30e-07, 6.10e-05, 4.72e-03, 0.0663}, {2.73e-07, -4.54e-06, 5.14e-03, 0.1300},
    {5.58e-08, -6.76e-06, 5.81e-03, 0.0479}, {3.00e-08, -3.85e-06, 5.52e-03, 0.0480},
    {3.23e-09, 1.66e-06, 5.06e-03, 0.0559},
};
static const double step_end_kmh[N_FIXED_STEPS] = {100.0, 120.0, 150.0, 180.0};

/* SUBSET-026 A.3.7: AD_n for n = 1..5 (index 0..4), in Horner form. */
static double ad_n(int n, double l)
{
    const double *c = ad_coef[n];
    return ((c[0] * l + c[1]) * l + c[2]) * l + c[3];
}

/* Append one step (docs/etcs.md section 0 step representation); the callers of
 * SUBSET-026 A.3.7 stay within BC_ETCS_MAX_STEPS. */
static void step_push(bc_step_fn *f, double from, double value)
{
    f->from[f->n] = from;
    f->value[f->n] = value;
    f->n++;
}

/* SUBSET-026 A.3.7: AD_0 = 0.0075 lambda0 + 0.076 from 0 to V_lim, then
 * the AD_n of the interval V_lim falls in, then AD_n from each fixed step
 * (100, 120, 150, 180 km/h) that exceeds V_lim; a fixed step at or below
 * V_lim is dropped. At most 6 entries (<= BC_ETCS_MAX_STEPS). */
void bc_conversion_basic_decel(double lambda0_pct, bc_step_fn *ret)
{
    double v_lim_mps = bc_conversion_v_lim_mps(lambda0_pct);
    double key_mps[N_FIXED_STEPS];
    bc_step_fn f = {.n = 0};
    int k = 0;

    for (int j = 0; j < N_FIXED_STEPS; j++)
        key_mps[j] = bc_kmh_to_mps(step_end_kmh[j]);

    step_push(&f, 0.0, 0.0075 * lambda0_pct + 0.076);
    while (k < N_FIXED_STEPS && !(v_lim_mps < key_mps[k]))
        k++;
    step_push(&f, v_lim_mps, ad_n(k, lambda0_pct));
    for (int j = k; j < N_FIXED_STEPS; j++)
        step_push(&f, key_mps[j], ad_n(j + 1, lambda0_pct));
    *ret = f;
}

/* SUBSET-026 A.3.7: A_brake_emergency(V) is the basic deceleration for
 * lambda0 = lambda. */
void bc_conversion_emergency_decel(double lambda_pct, bc_step_fn *ret)
{
    bc_conversion_basic_decel(lambda_pct, ret);
}

/* SUBSET-026 A.3.7: A_brake_service(V) is the basic deceleration for
 * lambda0 = min(lambda, 135) (a NaN lambda stays NaN). */
void bc_conversion_service_decel(double lambda_pct, bc_step_fn *ret)
{
    double l0 = lambda_pct > LAMBDA_SERVICE_MAX_PCT ? LAMBDA_SERVICE_MAX_PCT : lambda_pct;
    bc_conversion_basic_decel(l0, ret);
}

/* One row of the A.3.8 / A.3.9 tables: T = a + b x + c x^2, x = L/100,
 * with L = max(400, L_TRAIN) where min_400 is set. */
typedef struct time_row {
    bool applicable;
    double a, b, c;
    bool min_400;
} time_row;

enum { BRAKE_EB = 0, BRAKE_SB, N_BRAKES };
enum { LEN_SHORT = 0, LEN_LONG, N_LENS }; /* L <= 900 m, 900 < L <= 1500 m */

/* SUBSET-026 A.3.8 (emergency) and A.3.9 (full service), docs/etcs.md 2.3:
 * per position, EB and SB, the <= 900 m and the 900-1500 m row. */
#define N_POSITIONS 3
static const time_row time_rows[N_POSITIONS][N_BRAKES][N_LENS] =
    {
        [BC_BRAKE_POSITION_PASSENGER_P] =
            {
                [BRAKE_EB] = {{true, 2.30, 0.00, 0.17, true}, {false, 0.0, 0.0, 0.0, false}},
                [BRAKE_SB] = {{true, 3.00, 1.50, 0.10, false}, {false, 0.0, 0.0, 0.0, false}},
            },
        [BC_BRAKE_POSITION_FREIGHT_P] =
            {
                [BRAKE_EB] = {{true, 2.30, 0.00, 0.17, true}, {true, -0.40, 1.60, 0.03, true}},
                [BRAKE_SB] = {{true, 3.00, 2.77, 0.00, false}, {true, 10.50, 0.32, 0.18, false}},
            },
        [BC_BRAKE_POSITION_FREIGHT_G] =
            {
                [BRAKE_EB] = {{true, 12.00, 0.00, 0.05, false}, {true, -0.40, 1.60, 0.03, false}},
                [BRAKE_SB] = {{true, 3.00, 2.77, 0.00, true}, {true, 10.50, 0.32, 0.18, true}},
            },
};

/* SUBSET-026 A.3.8.6 / A.3.9.8 (4.0.0) reaction times [s], docs/etcs.md 2.3. */
static const double t_react_s[N_POSITIONS][N_BRAKES] = {
    [BC_BRAKE_POSITION_PASSENGER_P] = {1.42, 1.06},
    [BC_BRAKE_POSITION_FREIGHT_P] = {2.99, 2.07},
    [BC_BRAKE_POSITION_FREIGHT_G] = {9.30, 5.70},
};

/* SUBSET-026 A.3.8 / A.3.9: Ct = 0.16 for freight in G, 0.20 otherwise. */
static double ct_of(bc_brake_position pos)
{
    return pos == BC_BRAKE_POSITION_FREIGHT_G ? 0.16 : 0.20;
}

/* SUBSET-026 A.3.8 / A.3.9: T_brake_basic = a + b (L/100) + c (L/100)^2 with
 * the "L used" of the row. */
static double t_basic_s(const time_row *r, double length_m)
{
    double l_m = r->min_400 && length_m < L_MIN_USED_M ? L_MIN_USED_M : length_m;
    double x = l_m / 100.0;
    return r->a + r->b * x + r->c * x * x;
}

/* SUBSET-026 A.3.8 (emergency) and A.3.9 (full service): T_brake_basic from
 * the row chosen by the real length, cm0 = basic (V_target = 0), cmt = kto
 * basic (V_target > 0), kto = 1 + Ct (A.3.8 / A.3.9), and the 4.0.0
 * reaction times (A.3.8.6 / A.3.9.8). */
int bc_conversion_times_compute(bc_brake_position pos, double length_m, bc_conversion_times *ret)
{
    if (!position_valid(pos) || !(length_m >= 0.0 && length_m <= length_max_m(pos)))
        return -EDOM;

    int len = length_m <= L_SPLIT_M ? LEN_SHORT : LEN_LONG;
    const time_row *eb = &time_rows[pos][BRAKE_EB][len];
    const time_row *sb = &time_rows[pos][BRAKE_SB][len];
    if (!eb->applicable || !sb->applicable)
        return -EDOM;

    double kto = 1.0 + ct_of(pos);
    double t_be = t_basic_s(eb, length_m);
    double t_bs = t_basic_s(sb, length_m);
    bc_conversion_times t = {
        .t_be_cm0_s = t_be,
        .t_be_cmt_s = kto * t_be,
        .t_bs_cm0_s = t_bs,
        .t_bs_cmt_s = kto * t_bs,
        .t_be_react_s = t_react_s[pos][BRAKE_EB],
        .t_bs_react_s = t_react_s[pos][BRAKE_SB],
        .kto = kto,
    };
    *ret = t;
    return 0;
}
