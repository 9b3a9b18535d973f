/* Supervision of the speed and distance limits (SUBSET-026 3.13.10,
 * docs/etcs.md section 9): from the train's speed and fronts, the
 * ceiling speed V_MRSP and the limit locations of each target (computed by
 * lib/etcs/limits for the current speed), decide the monitoring type (CSM,
 * TSM, RSM), the supervision status, the train-interface commands (TCO, SB,
 * EB) and the most relevant displayed target (MRDT) with its target distance.
 *
 * The module only decides; it computes no curve. All state is the caller's
 * bc_sup_state, there is no allocation and no global state, and the same
 * sequence of inputs gives bit-identical outputs. Design note:
 * docs/supervision.md.
 *
 * Units: speeds in m/s (>= 0), locations in m counted from the on-board
 * reference in the running direction (docs/etcs.md 0). A limit location that does
 * not exist (a limit beyond its ceiling cut, an SBI inside the release speed
 * area, an RSM start that does not derive from this target) is +INFINITY:
 * it is never passed. NaN is never a valid input. */
#ifndef BC_ETCS_SUPERVISE_H
#define BC_ETCS_SUPERVISE_H

#include <stdbool.h>
#include <stdint.h>

#include "etcs/model.h"

/* Most targets one cycle supervises (EOA and SvL count as one each). */
#define BC_SUP_MAX_TARGETS 12

typedef enum { BC_SUP_CSM = 0, BC_SUP_TSM, BC_SUP_RSM } bc_sup_monitoring;

/* In increasing priority (SUBSET-026 3.13.10.2). */
typedef enum {
    BC_SUP_NORMAL = 0,
    BC_SUP_INDICATION,
    BC_SUP_OVERSPEED,
    BC_SUP_WARNING,
    BC_SUP_INTERVENTION,
} bc_sup_status;

typedef enum {
    BC_SUP_TARGET_MRSP = 0, /* MRSP speed decrease (EBD-based, dmaxsafefront) */
    BC_SUP_TARGET_LOA,      /* limit of authority (EBD-based, dmaxsafefront) */
    BC_SUP_TARGET_EOA,      /* end of authority (SBD-based, destfront) */
    BC_SUP_TARGET_SVL,      /* supervised location (EBD-based, dmaxsafefront) */
} bc_sup_target_kind;

/* What the train and the national values allow. */
typedef struct bc_sup_config {
    bool sb_interface;  /* SB command implemented (train sb_command) */
    bool q_nvsbtsmperm; /* SB command may be used in TSM (default true) */
    bool q_nvemrrls;    /* true: EB revoked with r1/r3; false (default): at standstill only */
} bc_sup_config;

/* One target with its limits valid for the current V_est. The limits of an
 * EOA are compared with destfront (d_sbi_m is its SBI1), those of MRSP, LOA
 * and SvL targets with dmaxsafefront (d_sbi_m is SBI2). Normally
 * d_i_m <= d_p_m <= d_w_m <= d_sbi_m <= d_ebi_m; the module does not rely
 * on it. */
typedef struct bc_sup_target {
    uint32_t id; /* caller's identity of the target; unique in one cycle. A
                    target keeps its id only while it is the same target
                    (kind, location, speed); the MRDT is tracked by id */
    bc_sup_target_kind kind;
    double v_target_mps;    /* MRSP/LOA: V_target >= 0; EOA/SvL: must be 0 */
    double v_release_mps;   /* EOA/SvL: V_release, 0 = none; if both EOA and
                               SvL are given they must agree. Ignored otherwise */
    double v_permitted_mps; /* braking-to-target permitted speed of this target
                               at the current front (its P curve, >= 0); orders
                               the MRDT candidates */
    double d_target_m;      /* the target location (EOA, SvL, LOA, MRSP start) */
    double d_i_m, d_p_m, d_w_m, d_sbi_m;
    double d_ebi_m;  /* ignored for an EOA (it has no EBD) */
    double d_p_vt_m; /* d_P evaluated at V_est = V_target (docs/etcs.md 7.8): the
                        MRSP/LOA target distance, and the MRDT's P for masking */
    double d_rsm_m;  /* EOA/SvL: the start of release speed monitoring if it
                        derives from this target's SBI (EOA: SBI1, SvL: SBI2);
                        +INFINITY otherwise. Giving both is allowed: passing
                        either one is the most restrictive choice of docs/etcs.md 8 */
    double d_i_at_vt_m[BC_SUP_MAX_TARGETS]; /* [j]: d_I of this target evaluated
                         at the target speed of targets[j] (for masking when
                         targets[j] is the MRDT); +INFINITY = not computed,
                         never masked */
    bool beyond_trip;                       /* lies between the trip location and the SvL (excluded
                                               from the second alternative of Table 16 [1]) */
} bc_sup_target;

/* One cycle's inputs. */
typedef struct bc_sup_input {
    double v_est_mps;             /* V_est >= 0 */
    double d_est_front_m;         /* destfront */
    double d_max_safe_front_m;    /* dmaxsafefront >= destfront */
    double d_min_safe_front_m;    /* dminsafefront <= destfront */
    bool standstill;              /* the standstill detection (r0) */
    double v_mrsp_mps;            /* V_MRSP at the current front, > 0 */
    bool targets_updated;         /* the target list changed this cycle (new MA,
                                     new MRSP, ...): Table 16 [4], [5] */
    int n_targets;                /* 0 .. BC_SUP_MAX_TARGETS */
    const bc_sup_target *targets; /* n_targets entries (may be NULL if 0); at
                                     most one EOA and one SvL */
} bc_sup_input;

/* The decision of one cycle. */
typedef struct bc_sup_output {
    bc_sup_monitoring monitoring;
    int transition;           /* the Table 16 transition taken this cycle, 1..6; 0 none */
    bc_sup_status status;     /* the highest active status */
    bool warning;             /* status is Warning (the DMI's warning sound) */
    bool tco, sb, eb;         /* train-interface commands, after the SB -> EB
                                 conversion (sb is never true without an SB interface) */
    int mrdt_index;           /* index into input targets; -1 (always in CSM) if none */
    double target_distance_m; /* of the MRDT (docs/etcs.md 9), >= 0; 0 if none */
    bool trip;                /* level 2 trip condition: dminsafefront beyond the
                                 EOA or an LOA location (the trip itself is not
                                 handled here) */
} bc_sup_output;

/* Caller-owned state between cycles. Fields are internal: read the
 * supervision through bc_sup_output, set them only through bc_sup_init. */
typedef struct bc_sup_state {
    bc_sup_monitoring monitoring;
    unsigned statuses; /* active statuses, bit (1u << bc_sup_status) */
    bool tco, sb, eb;  /* commands as triggered */
    bool sb_as_eb;     /* the SB command is applied as an EB command */
    bool has_mrdt;
    uint32_t mrdt_id;
    bool has_v_mrsp;
    double v_mrsp_prev_mps;
} bc_sup_state;

/* Start state: CSM, Normal, no command, no MRDT. */
void bc_sup_init(bc_sup_state *ret);

/* The configuration from the train (sb_command) and the national values
 * (Q_NVSBTSMPERM, Q_NVEMRRLS). */
void bc_sup_config_from_model(const bc_etcs_train *train, const bc_national_values *nv,
                              bc_sup_config *ret);

/* A target of the given kind with no limit (every location +INFINITY,
 * speeds 0, not beyond the trip location): fill in what exists. */
void bc_sup_target_init(bc_sup_target *ret, uint32_t id, bc_sup_target_kind kind);

/* One supervision cycle (SUBSET-026 3.13.10): the Table 16 transition, the
 * command keeping on it, the triggering and revocation tables of the
 * monitoring type, the SB -> EB conversion and the MRDT. Returns 0 and
 * fills *ret, or -EINVAL (a NaN or negative speed, a NaN location, fronts
 * out of order, n_targets out of range, a duplicate id, two EOAs or SvLs,
 * a non-zero EOA/SvL target speed, EOA and SvL release speeds that differ);
 * on error *st and *ret are untouched and the caller applies its safe
 * reaction. */
int bc_sup_cycle(bc_sup_state *st, const bc_sup_config *cfg, const bc_sup_input *in,
                 bc_sup_output *ret);

/* "CSM" / "TSM" / "RSM"; "?" for a value out of range. */
const char *bc_sup_monitoring_name(bc_sup_monitoring m);

/* "normal", "indication", "overspeed", "warning", "intervention"; "?" else. */
const char *bc_sup_status_name(bc_sup_status s);

#endif
