/* The ETCS braking-curve problem as data (SUBSET-026 3.13, docs/etcs.md,
 * file form in docs/scenario.md): the train's braking description,
 * national values, the track ahead with one target, the train state and the
 * computation options. Fixed-size, SI units (speeds in m/s, converted once
 * from km/h at the file edge with bc_kmh_to_mps), no allocation.
 *
 * Step functions keep their keys in the unit the computation compares in
 * (m/s for speeds, m for lengths) and apply entry k for key_k < x <= key_k+1,
 * the first entry also at x = key_0 = 0, the last one open ended
 * (docs/etcs.md section 0). */
#ifndef BC_ETCS_MODEL_H
#define BC_ETCS_MODEL_H

#include <stdbool.h>

#define BC_ETCS_MAX_STEPS 7    /* deceleration models, Kdry_rst, Kwet_rst */
#define BC_ETCS_MAX_K_STEPS 5  /* Kv_int, Kr_int, Kn+, Kn- */
#define BC_ETCS_MAX_PROFILE 64 /* gradient, MRSP, reduced-adhesion elements */
#define BC_ETCS_NAME_MAX 128

/* A step function: n entries, from[0] == 0, strictly increasing. */
typedef struct bc_step_fn {
    int n;
    double from[BC_ETCS_MAX_STEPS]; /* m/s for speed steps, m for length steps */
    double value[BC_ETCS_MAX_STEPS];
} bc_step_fn;

/* The value for x under the "from_k < x <= from_k+1" rule (the first entry
 * also at 0, negative x takes the first entry). n must be >= 1. */
double bc_step_fn_eval(const bc_step_fn *f, double x);

typedef enum {
    BC_BRAKE_POSITION_PASSENGER_P = 0,
    BC_BRAKE_POSITION_FREIGHT_P,
    BC_BRAKE_POSITION_FREIGHT_G,
} bc_brake_position;

typedef enum { BC_BASELINE_3_3_0 = 0, BC_BASELINE_4_0_0 } bc_baseline;

/* One deceleration model with its build-up (docs/etcs.md 1.2): A_brake(V) as a
 * step function of speed [m/s -> m/s^2], the equivalent step time
 * T_brake_build_up and the reaction time (4.0.0; = t_build_up_s when not
 * given, i.e. no reduction). */
typedef struct bc_brake_model {
    bc_step_fn a_mps2;
    double t_build_up_s;
    double t_react_s;
} bc_brake_model;

/* The models of one special-brake combination of a gamma train. */
typedef struct bc_gamma_set {
    bc_brake_model emergency;
    bc_brake_model service;
    bc_step_fn kdry_rst; /* at the confidence level M_NVEBCL */
    bc_step_fn kwet_rst;
} bc_gamma_set;

typedef struct bc_gamma_train {
    bc_brake_position position;
    bc_gamma_set normal;
    bool has_inhibited;
    bc_gamma_set inhibited; /* inside track.special_brake_inhibition */
} bc_gamma_train;

/* Kv_int: a plain step function (freight positions, or a passenger train
 * given one set), or the conventional-passenger a/b pair interpolated on
 * A_ebmax between the pivots A_NVP12 and A_NVP23 (docs/etcs.md 4.2). */
typedef struct bc_kv_int {
    bool is_ab;
    bc_step_fn k;    /* !is_ab */
    bc_step_fn a, b; /* is_ab: same speed steps */
    double a_nvp12_mps2, a_nvp23_mps2;
} bc_kv_int;

typedef struct bc_lambda_train {
    double lambda_pct;
    bc_brake_position position;
    bc_kv_int kv_int;  /* default 0.7 for every speed */
    bc_step_fn kr_int; /* length steps [m]; default 0.9 */
    double kt_int;     /* default 1.1 */
} bc_lambda_train;

/* A_brake_normal_service and Kn+/Kn- for the guidance curve. */
typedef struct bc_normal_service {
    bool present;
    bc_step_fn a_mps2;
    bc_step_fn kn_plus; /* m/s^2 per (grad/1000), speed steps */
    bc_step_fn kn_minus;
} bc_normal_service;

typedef enum { BC_TRAIN_LAMBDA = 0, BC_TRAIN_GAMMA } bc_train_kind;

typedef struct bc_etcs_train {
    bc_train_kind kind;
    bc_lambda_train lambda; /* kind == LAMBDA */
    bc_gamma_train gamma;   /* kind == GAMMA */
    double length_m;
    double max_speed_mps;
    double rotating_mass_nominal_pct; /* NaN: unknown (15 % uphill / 2 % downhill) */
    double traction_cut_off_s;
    bool sb_command;
    bool sb_feedback;
    bool tco_interface;
    bool special_brake_adhesion_independent;
    bc_normal_service normal_service;
    double antenna_offset_m;
} bc_etcs_train;

/* National values (A.3.2 defaults by bc_national_values_default). */
typedef struct bc_national_values {
    bool q_nvsbtsmperm;           /* true */
    bool q_nvemrrls;              /* false: EB released at standstill only */
    bool q_nvguiperm;             /* false */
    bool q_nvsbfbperm;            /* false */
    bool q_nvinhsmicperm;         /* false */
    double v_nvrel_mps;           /* 40 km/h */
    double m_nvavadh;             /* 0 */
    double m_nvebcl_pct;          /* 99.9999999, informative */
    double a_nvmaxredadh_mps2[3]; /* 1.0, 0.7, 0.7; NaN = requests DMI information, no limit */
    double q_nvlocacc_m;          /* 12 */
} bc_national_values;

void bc_national_values_default(bc_national_values *ret);

typedef struct bc_gradient_elem {
    double from_m;
    double permille; /* uphill positive */
} bc_gradient_elem;

typedef struct bc_mrsp_elem {
    double from_m;
    double speed_mps;
} bc_mrsp_elem;

typedef struct bc_zone {
    double from_m, to_m;
} bc_zone;

typedef enum { BC_TARGET_EOA_SVL = 0, BC_TARGET_LOA, BC_TARGET_MRSP } bc_target_kind;

typedef struct bc_target {
    bc_target_kind kind;
    double eoa_m, svl_m; /* EOA_SVL: svl_m >= eoa_m; reference location R = eoa_m */
    double location_m;   /* LOA, MRSP: reference location R */
    double speed_mps;    /* LOA, MRSP: V_target (> 0 for LOA); 0 for EOA_SVL */
} bc_target;

typedef enum {
    BC_RELEASE_NONE = 0,
    BC_RELEASE_FIXED,
    BC_RELEASE_NATIONAL,
    BC_RELEASE_ONBOARD,
} bc_release_kind;

typedef struct bc_release_speed {
    bc_release_kind kind;
    double v_mps; /* FIXED */
    double t41_s; /* ONBOARD (required in level 1; NaN if absent) */
} bc_release_speed;

typedef struct bc_track {
    int n_gradients;
    bc_gradient_elem
        gradients[BC_ETCS_MAX_PROFILE]; /* strictly increasing from_m; before the first: 0 */
    int n_mrsp;
    bc_mrsp_elem mrsp[BC_ETCS_MAX_PROFILE]; /* before the first: the first's speed */
    bc_target target;
    bc_release_speed release;
    int level;                               /* 1 or 2 */
    double lrbg_location_m, lrbg_q_locacc_m; /* defaults: front_m, Q_NVLOCACC */
    int n_reduced_adhesion;
    bc_zone reduced_adhesion[BC_ETCS_MAX_PROFILE]; /* each applies to fronts from_m .. to_m + L */
    bool has_inhibition;
    double inhibition_from_m;
} bc_track;

typedef struct bc_train_state {
    double front_m; /* destfront */
    double v_mps;   /* V_est */
    double a_mps2;  /* measured acceleration */
} bc_train_state;

typedef enum { BC_SPEED_INACCURACY_SUBSET041 = 0, BC_SPEED_INACCURACY_NONE } bc_speed_inaccuracy;

typedef struct bc_etcs_options {
    bc_baseline baseline;
    bc_speed_inaccuracy speed_inaccuracy;
    double over_m, under_m; /* position confidence interval */
} bc_etcs_options;

typedef struct bc_scenario {
    char name[BC_ETCS_NAME_MAX];   /* "" if absent */
    char source[BC_ETCS_NAME_MAX]; /* truncated; "" if absent */
    bc_etcs_train train;
    bc_national_values nv;
    bc_track track;
    bc_train_state state;
    bc_etcs_options options;
} bc_scenario;

#endif
