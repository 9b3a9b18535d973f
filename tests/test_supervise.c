/* Supervision (lib/etcs/supervise.c) and service brake feedback
 * (lib/etcs/sbfeedback.c): one named test per row of the triggering and
 * revocation tables of docs/etcs.md 9 (CSM, TSM MRSP/LOA, TSM
 * EOA/SvL, RSM), the Table 16 transitions, command keeping, Q_NVEMRRLS,
 * the SB -> EB conversion, the MRDT, and the A.3.10 algorithm of docs/etcs.md 10.
 *
 * The limit locations are fixed per layout (the module only compares); a
 * lower speed, which in reality moves the limits ahead, is modelled by
 * moving the front back. Speed bands at V_MRSP = 120 km/h (docs/etcs.md 6 by
 * hand): dV_warning 4.333, dV_sbi 5.95, dV_ebi 8.25 km/h; at 80 km/h (and
 * 0) 4 / 5.5 / 7.5 km/h. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "etcs/sbfeedback.h"
#include "etcs/supervise.h"

#define KMH(v) ((v) / 3.6)

/* Layouts of targets (limits in m; EOA limits for destfront, others for
 * dmaxsafefront). */
typedef enum {
    L_N,   /* no target */
    L_M,   /* MRSP 80 km/h: I 1000, P 1100, W 1150, SBI2 1200, EBI 1300 */
    L_E,   /* EOA I 1000 P 1100 W 1150 SBI1 1200, RSM start 1800 (SBI1);
              SvL I 1010 P 1110 W 1160 SBI2 1210 EBI 1300 */
    L_ES,  /* L_E with the RSM start 1800 on the SvL (SBI2) */
    L_EX,  /* a new MA: L_E moved 800 m ahead, new ids */
    L_EM,  /* L_E and an MRSP 20 km/h target with L_M's limits */
    L_EMB, /* L_EM with that MRSP target beyond the trip location */
    L_MM,  /* L_M and an MRSP 60 km/h target: I 1000 P 1040 W 1400 SBI 1500 EBI 1600 */
} layout;

typedef struct step {
    bool used;
    layout lay;
    double v_kmh, dest_m, over_m;
    bool standstill;
    double vm_kmh; /* 0: 120 */
    bool updated;
} step;

#define S(l, v, d)                                                                                 \
    {                                                                                              \
        true, l, v, d, 0.0, false, 0.0, false                                                      \
    }
#define SO(l, v, d, o)                                                                             \
    {                                                                                              \
        true, l, v, d, o, false, 0.0, false                                                        \
    }
#define STILL(l, d, o)                                                                             \
    {                                                                                              \
        true, l, 0.0, d, o, true, 0.0, false                                                       \
    }
#define SVM(l, v, d, vm)                                                                           \
    {                                                                                              \
        true, l, v, d, 0.0, false, vm, false                                                       \
    }
#define SU(l, v, d)                                                                                \
    {                                                                                              \
        true, l, v, d, 0.0, false, 0.0, true                                                       \
    }

enum { NO_SB_IF = 1, NO_SBTSM = 2, EMRRLS = 4 };
enum { T_ = 1, S_ = 2, E_ = 4 };
#define X (-1) /* transition not checked */

typedef struct row {
    const char *name;
    unsigned cfg;
    double vr_kmh;
    step steps[4]; /* run in order; the last used one is checked */
    bc_sup_monitoring mon;
    bc_sup_status status;
    unsigned cmd;
    int tr;
} row;

/* A row: name, flags, V_release [km/h], expected monitoring, status,
 * commands, transition (X: not checked), then the steps. */
#define R(name, cfg, vr, mon, st, cmd, tr, ...)                                                    \
    {                                                                                              \
        name, cfg, vr, {__VA_ARGS__}, mon, st, cmd, tr                                             \
    }

#define CSM BC_SUP_CSM
#define TSM BC_SUP_TSM
#define RSM BC_SUP_RSM
#define NOR BC_SUP_NORMAL
#define IND BC_SUP_INDICATION
#define OVS BC_SUP_OVERSPEED
#define WRN BC_SUP_WARNING
#define INT BC_SUP_INTERVENTION

static const row rows[] = {
    /* CSM (SUBSET-026 3.13.10.3) */
    R("csm_t1_normal_at_mrsp", 0, 0, CSM, NOR, 0, 0, S(L_N, 120, 0)),
    R("csm_t2_overspeed_above_mrsp", 0, 0, CSM, OVS, 0, 0, S(L_N, 122, 0)),
    R("csm_t3_warning_above_warning_margin", 0, 0, CSM, WRN, 0, 0, S(L_N, 125, 0)),
    R("csm_t4_sb_above_sbi_margin", 0, 0, CSM, INT, S_, 0, S(L_N, 127, 0)),
    R("csm_t5_eb_above_ebi_margin", 0, 0, CSM, INT, S_ | E_, 0, S(L_N, 129, 0)),
    R("csm_r0_standstill_revokes_eb", 0, 0, CSM, NOR, 0, 0, S(L_N, 129, 0), STILL(L_N, 0, 0)),
    R("csm_r1_revokes_sb_at_mrsp", 0, 0, CSM, NOR, 0, 0, S(L_N, 127, 0), S(L_N, 110, 0)),
    R("csm_r1_keeps_eb_without_nvemrrls", 0, 0, CSM, INT, E_, 0, S(L_N, 129, 0), S(L_N, 110, 0)),
    R("csm_r1_revokes_eb_with_nvemrrls", EMRRLS, 0, CSM, NOR, 0, 0, S(L_N, 129, 0), S(L_N, 110, 0)),
    R("csm_sb_kept_between_mrsp_and_sbi", 0, 0, CSM, INT, S_, 0, S(L_N, 127, 0), S(L_N, 122, 0)),
    R("csm_warning_kept_until_mrsp", 0, 0, CSM, WRN, 0, 0, S(L_N, 125, 0), S(L_N, 122, 0)),
    R("csm_r1_revokes_warning", 0, 0, CSM, NOR, 0, 0, S(L_N, 125, 0), S(L_N, 122, 0),
      S(L_N, 110, 0)),

    /* TSM, MRSP/LOA target (SUBSET-026 3.13.10.4) */
    R("tsm_mrsp_t3_indication_between_i_and_p", 0, 0, TSM, IND, 0, 1, S(L_M, 100, 1050)),
    R("tsm_mrsp_t4_overspeed_beyond_p", 0, 0, TSM, OVS, 0, 1, S(L_M, 100, 1120)),
    R("tsm_mrsp_t6_overspeed_above_mrsp_before_w", 0, 0, TSM, OVS, 0, 1, S(L_M, 122, 1120)),
    R("tsm_mrsp_t7_tco_beyond_w", 0, 0, TSM, WRN, T_, 1, S(L_M, 100, 1170)),
    R("tsm_mrsp_t7_not_below_vt_plus_dv_warning", 0, 0, TSM, OVS, 0, 1, S(L_M, 82, 1170)),
    R("tsm_mrsp_t9_tco_above_warning_margin", 0, 0, TSM, WRN, T_, 1, S(L_M, 125, 1050)),
    R("tsm_mrsp_t10_sb_beyond_sbi2", 0, 0, TSM, INT, T_ | S_, 1, S(L_M, 100, 1250)),
    R("tsm_mrsp_t10_not_below_vt_plus_dv_sbi", 0, 0, TSM, WRN, T_, 1, S(L_M, 85, 1250)),
    R("tsm_mrsp_t12_sb_above_sbi_margin", 0, 0, TSM, INT, S_, 1, S(L_M, 127, 1050)),
    R("tsm_mrsp_t13_eb_beyond_ebi", 0, 0, TSM, INT, T_ | S_ | E_, 1, S(L_M, 100, 1350)),
    R("tsm_mrsp_t13_not_below_vt_plus_dv_ebi", 0, 0, TSM, INT, T_ | S_, 1, S(L_M, 87, 1350)),
    R("tsm_mrsp_t15_eb_above_ebi_margin", 0, 0, TSM, INT, E_, 1, S(L_M, 129, 1050)),
    R("tsm_mrsp_r0_standstill_revokes_eb", 0, 0, TSM, IND, 0, 0, S(L_M, 100, 1350),
      STILL(L_M, 1360, 0)),
    R("tsm_mrsp_r1_keeps_eb_above_standstill", 0, 0, TSM, INT, E_, 0, S(L_M, 100, 1350),
      S(L_M, 70, 1290)),
    R("tsm_mrsp_r1_revokes_tco_sb_at_target_speed", 0, 0, TSM, IND, 0, 0, S(L_M, 100, 1250),
      S(L_M, 70, 1290)),
    R("tsm_mrsp_r1_revokes_eb_with_nvemrrls", EMRRLS, 0, TSM, IND, 0, 0, S(L_M, 100, 1350),
      S(L_M, 70, 1290)),
    R("tsm_mrsp_r3_revokes_at_or_before_p", 0, 0, TSM, IND, 0, 0, S(L_M, 100, 1250),
      S(L_M, 100, 1100)),
    R("tsm_mrsp_r3_not_beyond_p", 0, 0, TSM, INT, T_ | S_, 0, S(L_M, 100, 1250), S(L_M, 100, 1120)),
    R("tsm_mrsp_r3_keeps_eb_without_nvemrrls", 0, 0, TSM, INT, E_, 0, S(L_M, 100, 1350),
      S(L_M, 100, 1050)),
    R("tsm_mrsp_r3_revokes_eb_with_nvemrrls", EMRRLS, 0, TSM, IND, 0, 0, S(L_M, 100, 1350),
      S(L_M, 100, 1050)),
    R("tsm_mrsp_warning_kept_until_p", 0, 0, TSM, WRN, T_, 0, S(L_M, 100, 1170), S(L_M, 100, 1120)),

    /* TSM, EOA/SvL with release speed 30 km/h (SUBSET-026 3.13.10.4) */
    R("tsm_eoa_t0_indication_at_release_speed", 0, 30, TSM, IND, 0, 1, S(L_E, 30, 1050)),
    R("tsm_eoa_t1_overspeed_at_release_speed", 0, 30, TSM, OVS, 0, 1, S(L_E, 30, 1120)),
    R("tsm_eoa_t2_tco_at_release_speed", 0, 30, TSM, WRN, T_, 1, S(L_E, 30, 1170)),
    R("tsm_eoa_t3_indication", 0, 30, TSM, IND, 0, 1, S(L_E, 60, 1050)),
    R("tsm_eoa_t4_passed_p_by_eoa_destfront", 0, 30, TSM, OVS, 0, 1, SO(L_E, 60, 1105, 0)),
    R("tsm_eoa_t4_passed_p_by_svl_maxsafefront", 0, 30, TSM, OVS, 0, 1, SO(L_E, 60, 1090, 25)),
    R("tsm_eoa_p_not_passed_when_neither_front_passes", 0, 30, TSM, IND, 0, 1,
      SO(L_E, 60, 1095, 10)),
    R("tsm_eoa_t6_overspeed_above_mrsp", 0, 30, TSM, OVS, 0, 1, S(L_E, 122, 1050)),
    R("tsm_eoa_t7_tco_beyond_w_of_eoa", 0, 30, TSM, WRN, T_, 1, SO(L_E, 60, 1155, 0)),
    R("tsm_eoa_t7_tco_beyond_w_of_svl", 0, 30, TSM, WRN, T_, 1, SO(L_E, 60, 1140, 25)),
    R("tsm_eoa_t9_tco_above_warning_margin", 0, 30, TSM, WRN, T_, 1, S(L_E, 125, 1050)),
    R("tsm_eoa_t10_sb_beyond_sbi1_of_eoa", 0, 30, TSM, INT, T_ | S_, 1, SO(L_E, 60, 1205, 0)),
    R("tsm_eoa_t10_sb_beyond_sbi2_of_svl", 0, 30, TSM, INT, T_ | S_, 1, SO(L_E, 60, 1190, 25)),
    R("tsm_eoa_t12_sb_above_sbi_margin", 0, 30, TSM, INT, S_, 1, S(L_E, 127, 1050)),
    R("tsm_eoa_t13_eb_beyond_ebi_of_svl", 0, 30, TSM, INT, T_ | S_ | E_, 1, SO(L_E, 60, 1290, 15)),
    R("tsm_eoa_t15_eb_above_ebi_margin", 0, 30, TSM, INT, E_, 1, S(L_E, 129, 1050)),
    R("tsm_eoa_r0_standstill_revokes_eb", 0, 30, TSM, IND, 0, 0, SO(L_E, 60, 1290, 15),
      STILL(L_E, 1295, 15)),
    R("tsm_eoa_r1_revokes_sb_below_release_speed", 0, 30, TSM, IND, 0, 0, S(L_E, 60, 1205),
      S(L_E, 20, 1210)),
    R("tsm_eoa_r1_keeps_eb_without_nvemrrls", 0, 30, TSM, INT, E_, 0, SO(L_E, 60, 1290, 15),
      SO(L_E, 20, 1295, 15)),
    R("tsm_eoa_r1_revokes_eb_with_nvemrrls", EMRRLS, 30, TSM, IND, 0, 0, SO(L_E, 60, 1290, 15),
      SO(L_E, 20, 1295, 15)),

    /* no release speed: at V = 0 the EB goes by r1 (Vr = 0), not r0 */
    R("tsm_eoa_r1_no_release_speed_revokes_eb_at_zero", 0, 0, TSM, IND, 0, 0, SO(L_E, 60, 1290, 15),
      S(L_E, 0, 1050)),
    R("tsm_eoa_r3_revokes_before_p", 0, 30, TSM, IND, 0, 0, S(L_E, 60, 1205), S(L_E, 60, 1050)),
    R("tsm_eoa_r3_blocked_by_svl_p", 0, 30, TSM, INT, T_ | S_, 0, S(L_E, 60, 1205),
      SO(L_E, 60, 1090, 25)),
    R("tsm_eoa_r3_keeps_eb_without_nvemrrls", 0, 30, TSM, INT, E_, 0, SO(L_E, 60, 1290, 15),
      S(L_E, 60, 1050)),
    R("tsm_eoa_r3_revokes_eb_with_nvemrrls", EMRRLS, 30, TSM, IND, 0, 0, SO(L_E, 60, 1290, 15),
      S(L_E, 60, 1050)),
    R("tsm_eoa_release_speed_above_mrsp_counts_as_none", 0, 130, TSM, WRN, T_, 1, S(L_E, 60, 1170)),

    /* RSM (SUBSET-026 3.13.10.5) */
    R("rsm_t1_indication_at_release_speed", 0, 30, RSM, IND, 0, 2, S(L_E, 30, 1850)),
    R("rsm_t2_eb_above_release_speed", 0, 30, RSM, INT, E_, 2, S(L_E, 35, 1850)),
    R("rsm_r0_standstill_revokes_eb", 0, 30, RSM, IND, 0, 0, S(L_E, 35, 1850), STILL(L_E, 1860, 0)),
    R("rsm_r1_keeps_eb_even_with_nvemrrls", EMRRLS, 30, RSM, INT, E_, 0, S(L_E, 35, 1850),
      S(L_E, 25, 1860)),
    R("rsm_r1_warning_not_used", 0, 30, RSM, IND, 0, 2, S(L_E, 60, 1170), S(L_E, 25, 1850)),

    /* Table 16 transitions */
    R("tr1_csm_to_tsm_when_i_passed", 0, 0, TSM, IND, 0, 1, S(L_M, 100, 900), S(L_M, 100, 1050)),
    R("tr1_none_before_i", 0, 0, CSM, NOR, 0, 0, S(L_M, 100, 900)),
    R("tr1_none_at_standstill", 0, 30, CSM, NOR, 0, 0, STILL(L_E, 1050, 0)),
    R("tr1_none_for_target_speed_at_mrsp", 0, 0, CSM, WRN, 0, 0, SVM(L_M, 85, 1050, 80)),
    R("tr1_none_below_target_speed", 0, 0, CSM, NOR, 0, 0, S(L_M, 70, 1050)),
    R("tr1_none_below_release_speed_for_eoa", 0, 30, CSM, NOR, 0, 0, S(L_E, 25, 1050)),
    R("tr1_below_release_speed_by_other_target", 0, 30, TSM, IND, 0, 1, S(L_EM, 25, 1050)),
    R("tr1_not_by_target_beyond_trip_location", 0, 30, CSM, NOR, 0, 0, S(L_EMB, 25, 1050)),
    R("tr2_rsm_start_of_sbd_with_destfront", 0, 30, RSM, IND, 0, 2, SO(L_E, 25, 1801, 0)),
    R("tr2_rsm_start_of_sbd_not_with_maxsafefront", 0, 30, CSM, NOR, 0, 0, SO(L_E, 25, 1795, 10)),
    R("tr2_rsm_start_of_ebd_with_maxsafefront", 0, 30, RSM, IND, 0, 2, SO(L_ES, 25, 1795, 10)),
    R("tr2_tsm_to_rsm", 0, 30, RSM, IND, 0, 2, S(L_E, 60, 1050), S(L_E, 25, 1850)),
    R("tr3_tsm_to_csm_when_mrdt_removed", 0, 0, CSM, NOR, 0, 3, S(L_M, 100, 1050),
      S(L_N, 100, 1060)),
    R("tr3_rsm_to_csm_when_mrdt_removed", 0, 30, CSM, NOR, 0, 3, S(L_E, 25, 1850),
      S(L_N, 25, 1860)),
    R("tr4_rsm_to_tsm_on_new_target_list", 0, 30, TSM, IND, 0, 4, S(L_E, 25, 1850),
      SU(L_EX, 30, 1850)),
    R("tr5_tsm_to_rsm_on_update", 0, 30, RSM, IND, 0, 5, S(L_E, 60, 1050), SU(L_E, 25, 1850)),
    R("tr6_tsm_to_csm_when_mrsp_reaches_target_speed", 0, 0, CSM, NOR, 0, 6, S(L_M, 100, 1050),
      SVM(L_M, 75, 1060, 80)),
    R("tsm_kept_below_target_speed", 0, 0, TSM, IND, 0, 0, S(L_M, 100, 1050), S(L_M, 70, 1060)),

    /* command keeping on transitions */
    R("keep_tsm_to_csm_revokes_tco_keeps_sb", 0, 0, CSM, INT, S_, 3, S(L_M, 100, 1250),
      S(L_N, 125, 1260)),
    R("keep_tsm_to_csm_sb_until_csm_r1", 0, 0, CSM, NOR, 0, 0, S(L_M, 100, 1250), S(L_N, 125, 1260),
      S(L_N, 110, 1270)),
    R("keep_tsm_to_rsm_revokes_tco_sb_keeps_eb", 0, 30, RSM, INT, E_, 2, SO(L_E, 60, 1290, 15),
      S(L_E, 25, 1850)),
    R("keep_csm_to_tsm_sb_until_tsm_revocation", 0, 0, TSM, INT, S_, 1, S(L_M, 127, 900),
      S(L_M, 110, 1120)),
    R("keep_rsm_to_csm_eb_until_csm_revocation", 0, 30, CSM, INT, E_, 3, S(L_E, 35, 1850),
      S(L_N, 35, 1860)),
    R("keep_csm_to_rsm_sb_until_release_speed", 0, 30, RSM, IND, 0, 2, S(L_N, 127, 0),
      S(L_E, 25, 1850)),

    /* SB -> EB conversion */
    R("conv_no_sb_interface_sb_becomes_eb", NO_SB_IF, 0, CSM, INT, E_, 0, S(L_N, 127, 0)),
    R("conv_no_sb_interface_eb_revoked_like_sb", NO_SB_IF, 0, CSM, NOR, 0, 0, S(L_N, 127, 0),
      S(L_N, 110, 0)),
    R("conv_no_sb_interface_ebi_exceeded_keeps_eb", NO_SB_IF, 0, CSM, INT, E_, 0, S(L_N, 127, 0),
      S(L_N, 129, 0), S(L_N, 110, 0)),
    R("conv_sbtsmperm_no_tsm_sb_becomes_eb", NO_SBTSM, 0, TSM, INT, T_ | E_, 1, S(L_M, 100, 1250)),
    R("conv_sbtsmperm_no_csm_keeps_sb", NO_SBTSM, 0, CSM, INT, S_, 0, S(L_N, 127, 0)),
    R("conv_sbtsmperm_no_eb_revoked_like_sb", NO_SBTSM, 0, TSM, IND, 0, 0, S(L_M, 100, 1250),
      S(L_M, 100, 1050)),

    /* several targets, Intervention */
    R("command_revoked_only_when_all_targets_allow", 0, 0, TSM, INT, T_ | S_, 0, S(L_MM, 100, 1250),
      S(L_MM, 100, 1050)),
    R("intervention_revoked_with_last_brake_command", 0, 0, TSM, IND, 0, 0, S(L_MM, 100, 1250),
      S(L_MM, 100, 1050), S(L_MM, 100, 1030)),
    R("intervention_kept_while_eb_remains", 0, 0, CSM, INT, E_, 0, S(L_N, 129, 0), S(L_N, 110, 0)),
};

static bc_sup_target tgt(uint32_t id, bc_sup_target_kind kind, double vt_kmh, double vp_kmh,
                         const double lim[5], double shift)
{
    bc_sup_target t;
    bc_sup_target_init(&t, id, kind);
    t.v_target_mps = KMH(vt_kmh);
    t.v_permitted_mps = KMH(vp_kmh);
    t.d_i_m = lim[0] + shift;
    t.d_p_m = lim[1] + shift;
    t.d_w_m = lim[2] + shift;
    t.d_sbi_m = lim[3] + shift;
    t.d_ebi_m = lim[4] + shift;
    t.d_p_vt_m = 1900.0 + shift;
    t.d_target_m = 2000.0 + shift;
    return t;
}

static const double lim_m[5] = {1000, 1100, 1150, 1200, 1300};
static const double lim_eoa[5] = {1000, 1100, 1150, 1200, INFINITY};
static const double lim_svl[5] = {1010, 1110, 1160, 1210, 1300};
static const double lim_b[5] = {1000, 1040, 1400, 1500, 1600};

static int build_layout(layout lay, double vr_kmh, bc_sup_target *t)
{
    int n = 0;
    double shift = lay == L_EX ? 800.0 : 0.0;
    uint32_t id0 = lay == L_EX ? 20u : 10u;
    if (lay == L_M || lay == L_MM)
        t[n++] = tgt(1, BC_SUP_TARGET_MRSP, 80, 100, lim_m, 0.0);
    if (lay == L_MM)
        t[n++] = tgt(2, BC_SUP_TARGET_MRSP, 60, 90, lim_b, 0.0);
    if (lay == L_E || lay == L_ES || lay == L_EX || lay == L_EM || lay == L_EMB) {
        t[n] = tgt(id0 + 1, BC_SUP_TARGET_EOA, 0, 50, lim_eoa, shift);
        t[n].v_release_mps = KMH(vr_kmh);
        t[n].d_rsm_m = lay == L_ES ? INFINITY : 1800.0 + shift;
        n++;
        t[n] = tgt(id0 + 2, BC_SUP_TARGET_SVL, 0, 55, lim_svl, shift);
        t[n].v_release_mps = KMH(vr_kmh);
        t[n].d_target_m = 2050.0 + shift;
        t[n].d_rsm_m = lay == L_ES ? 1800.0 : INFINITY;
        n++;
    }
    if (lay == L_EM || lay == L_EMB) {
        t[n] = tgt(3, BC_SUP_TARGET_MRSP, 20, 40, lim_m, 0.0);
        t[n].beyond_trip = lay == L_EMB;
        n++;
    }
    return n;
}

static void build_input(const step *s, double vr_kmh, bc_sup_target *t, bc_sup_input *in)
{
    in->v_est_mps = KMH(s->v_kmh);
    in->d_est_front_m = s->dest_m;
    in->d_max_safe_front_m = s->dest_m + s->over_m;
    in->d_min_safe_front_m = s->dest_m - s->over_m;
    in->standstill = s->standstill;
    in->v_mrsp_mps = KMH(s->vm_kmh > 0.0 ? s->vm_kmh : 120.0);
    in->targets_updated = s->updated;
    in->n_targets = build_layout(s->lay, vr_kmh, t);
    in->targets = t;
}

static bc_sup_config make_cfg(unsigned flags)
{
    bc_sup_config c = {
        .sb_interface = !(flags & NO_SB_IF),
        .q_nvsbtsmperm = !(flags & NO_SBTSM),
        .q_nvemrrls = (flags & EMRRLS) != 0,
    };
    return c;
}

/* Invariants of every output: a brake command means Intervention, no SB
 * without an SB interface, no MRDT in CSM, warning iff Warning. */
static void check_invariants(const bc_sup_config *cfg, const bc_sup_output *o)
{
    if (o->sb || o->eb)
        assert_int_equal(o->status, BC_SUP_INTERVENTION);
    if (!cfg->sb_interface)
        assert_false(o->sb);
    if (o->monitoring == BC_SUP_CSM)
        assert_int_equal(o->mrdt_index, -1);
    assert_int_equal(o->warning, o->status == BC_SUP_WARNING);
    assert_true(o->target_distance_m >= 0.0);
}

static void run_row(void **state)
{
    const row *r = *state;
    bc_sup_config cfg = make_cfg(r->cfg);
    bc_sup_state st;
    bc_sup_init(&st);
    bc_sup_output o = {0};
    for (int k = 0; k < 4 && r->steps[k].used; k++) {
        bc_sup_target t[BC_SUP_MAX_TARGETS];
        bc_sup_input in;
        build_input(&r->steps[k], r->vr_kmh, t, &in);
        assert_int_equal(bc_sup_cycle(&st, &cfg, &in, &o), 0);
        check_invariants(&cfg, &o);
    }
    assert_string_equal(bc_sup_monitoring_name(o.monitoring), bc_sup_monitoring_name(r->mon));
    assert_string_equal(bc_sup_status_name(o.status), bc_sup_status_name(r->status));
    assert_int_equal(o.tco, (r->cmd & T_) != 0);
    assert_int_equal(o.sb, (r->cmd & S_) != 0);
    assert_int_equal(o.eb, (r->cmd & E_) != 0);
    if (r->tr != X)
        assert_int_equal(o.transition, r->tr);
}

/* One cycle on hand-built targets with dest = dmax = front. */
static bc_sup_output cycle_on(bc_sup_state *st, const bc_sup_target *t, int n, double v_kmh,
                              double front_m, double over_m)
{
    bc_sup_config cfg = make_cfg(0);
    bc_sup_input in = {
        KMH(v_kmh), front_m, front_m + over_m, front_m - over_m, false, KMH(120.0), false, n, t};
    bc_sup_output o;
    assert_int_equal(bc_sup_cycle(st, &cfg, &in, &o), 0);
    return o;
}

/* Two MRSP targets with passed I: the one with the lower permitted speed
 * is the MRDT; target distance d_P(V_target) - dmaxsafefront = 1900 - 1050
 * (hand). A third target whose I is not passed is no candidate. */
static void mrdt_is_lowest_permitted_speed_with_passed_i(void **state)
{
    (void)state;
    bc_sup_target t[3] = {tgt(1, BC_SUP_TARGET_MRSP, 80, 100, lim_m, 0.0),
                          tgt(2, BC_SUP_TARGET_MRSP, 70, 90, lim_m, 0.0),
                          tgt(3, BC_SUP_TARGET_MRSP, 60, 50, lim_m, 500.0)};
    bc_sup_state st;
    bc_sup_init(&st);
    bc_sup_output o = cycle_on(&st, t, 3, 100, 1050, 0);
    assert_int_equal(o.monitoring, BC_SUP_TSM);
    assert_int_equal(o.mrdt_index, 1);
    assert_near(o.target_distance_m, 850.0, 1e-9);
}

/* The incumbent stays while the other's permitted speed is higher, and is
 * replaced once it is lower or, equal, with a lower target speed. */
static void mrdt_kept_until_lower_or_equal_speed(void **state)
{
    (void)state;
    bc_sup_target t[2] = {tgt(1, BC_SUP_TARGET_MRSP, 80, 90, lim_m, 0.0),
                          tgt(2, BC_SUP_TARGET_MRSP, 70, 95, lim_m, 0.0)};
    bc_sup_state st;
    bc_sup_init(&st);
    assert_int_equal(cycle_on(&st, t, 2, 100, 1050, 0).mrdt_index, 0);
    t[1].v_permitted_mps = KMH(92);
    assert_int_equal(cycle_on(&st, t, 2, 100, 1051, 0).mrdt_index, 0);
    t[1].v_permitted_mps = KMH(90);
    assert_int_equal(cycle_on(&st, t, 2, 100, 1052, 0).mrdt_index, 1);
    t[0].v_permitted_mps = KMH(89);
    assert_int_equal(cycle_on(&st, t, 2, 100, 1053, 0).mrdt_index, 0);
}

/* The EOA's I at 80 km/h (1850 + over 10, in dmaxsafefront terms) lies in
 * rear of the MRSP target's P at 80 km/h (1900): the EOA replaces it. At
 * 1895 + 10 it no longer does. */
static void mrdt_replaced_by_masked_target(void **state)
{
    (void)state;
    bc_sup_target t[2] = {tgt(1, BC_SUP_TARGET_MRSP, 80, 100, lim_m, 0.0),
                          tgt(11, BC_SUP_TARGET_EOA, 0, 120, lim_eoa, 3000.0)};
    t[1].d_i_at_vt_m[0] = 1850.0;
    bc_sup_state st;
    bc_sup_init(&st);
    bc_sup_output o = cycle_on(&st, t, 2, 100, 1050, 10);
    assert_int_equal(o.mrdt_index, 1);
    assert_near(o.target_distance_m, 5000.0 - 1050.0, 1e-9);
    t[1].d_i_at_vt_m[0] = 1895.0;
    bc_sup_init(&st);
    assert_int_equal(cycle_on(&st, t, 2, 100, 1050, 10).mrdt_index, 0);
}

/* EOA/SvL target distance: max(min(d_EOA - destfront, d_SvL - dmaxsafefront),
 * 0) = min(2000 - 1050, 2050 - 1110) = 940 (hand). */
static void eoa_svl_target_distance_is_the_nearer_of_both(void **state)
{
    (void)state;
    bc_sup_target t[BC_SUP_MAX_TARGETS];
    int n = build_layout(L_E, 30, t);
    bc_sup_state st;
    bc_sup_init(&st);
    bc_sup_output o = cycle_on(&st, t, n, 60, 1050, 60);
    assert_true(o.mrdt_index >= 0);
    assert_near(o.target_distance_m, 940.0, 1e-9);
    o = cycle_on(&st, t, n, 60, 1050, 10);
    assert_near(o.target_distance_m, 950.0, 1e-9);
}

static void trip_when_min_safe_front_passes_eoa(void **state)
{
    (void)state;
    bc_sup_target t[BC_SUP_MAX_TARGETS];
    int n = build_layout(L_E, 30, t);
    bc_sup_state st;
    bc_sup_init(&st);
    assert_false(cycle_on(&st, t, n, 20, 2005, 10).trip);
    assert_true(cycle_on(&st, t, n, 20, 2011, 10).trip);
}

/* Bad inputs are -EINVAL and leave state and output untouched. */
static void bad_input_is_rejected_and_state_untouched(void **state)
{
    (void)state;
    bc_sup_config cfg = make_cfg(0);
    bc_sup_target t[BC_SUP_MAX_TARGETS + 1];
    bc_sup_state st, before;
    bc_sup_init(&st);
    step s0 = S(L_M, 100, 1250);
    bc_sup_input in;
    build_input(&s0, 0, t, &in);
    bc_sup_output o, o_before;
    assert_int_equal(bc_sup_cycle(&st, &cfg, &in, &o), 0);
    memcpy(&before, &st, sizeof st);
    memcpy(&o_before, &o, sizeof o);
    for (int k = 0; k < 7; k++) {
        step s = S(L_E, 60, 1050);
        build_input(&s, 30, t, &in);
        if (k == 0)
            in.v_est_mps = NAN;
        if (k == 1)
            t[1].kind = BC_SUP_TARGET_EOA; /* two EOAs */
        if (k == 2)
            t[1].id = t[0].id;
        if (k == 3)
            in.n_targets = BC_SUP_MAX_TARGETS + 1;
        if (k == 4)
            in.d_max_safe_front_m = in.d_est_front_m - 1.0;
        if (k == 5)
            t[1].v_release_mps = KMH(40);
        if (k == 6)
            t[0].d_p_m = NAN;
        assert_int_equal(bc_sup_cycle(&st, &cfg, &in, &o), -EINVAL);
        assert_memory_equal(&st, &before, sizeof st);
        assert_memory_equal(&o, &o_before, sizeof o);
    }
}

/* The same input sequence gives bit-identical outputs. */
static void same_inputs_give_identical_outputs(void **state)
{
    (void)state;
    const row *r = &rows[0];
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        if (strcmp(rows[i].name, "keep_tsm_to_csm_sb_until_csm_r1") == 0)
            r = &rows[i];
    bc_sup_output a[4], b[4];
    for (int pass = 0; pass < 2; pass++) {
        bc_sup_config cfg = make_cfg(r->cfg);
        bc_sup_state st;
        bc_sup_init(&st);
        for (int k = 0; k < 4 && r->steps[k].used; k++) {
            bc_sup_target t[BC_SUP_MAX_TARGETS];
            bc_sup_input in;
            build_input(&r->steps[k], r->vr_kmh, t, &in);
            bc_sup_output *o = pass == 0 ? &a[k] : &b[k];
            assert_int_equal(bc_sup_cycle(&st, &cfg, &in, o), 0);
            if (pass == 1) {
                assert_int_equal(a[k].status, b[k].status);
                assert_int_equal(a[k].monitoring, b[k].monitoring);
                assert_int_equal(a[k].eb, b[k].eb);
                assert_int_equal(a[k].sb, b[k].sb);
                assert_memory_equal(&a[k].target_distance_m, &b[k].target_distance_m,
                                    sizeof(double));
            }
        }
    }
}

/* ---- A.3.10 service brake feedback (docs/etcs.md 10) ---- */

/* Feed p from t0 to t1 in 0.5 s steps (exact in binary). */
static bc_sbfb_output feed(bc_sbfb_state *s, double t0, double t1, double p, bc_sup_monitoring m)
{
    bc_sbfb_output o = {0};
    for (double t = t0; t <= t1; t += 0.5)
        assert_int_equal(bc_sbfb_cycle(s, t, p, m, &o), 0);
    return o;
}

static bc_sbfb_output at(bc_sbfb_state *s, double t, double p, bc_sup_monitoring m)
{
    return feed(s, t, t, p, m);
}

/* A state with p0 = 500 kPa detected at t = 3 s; the next adaptation step
 * is due at t = 4 s, so calls in (3, 4) s see p0 = 500 exactly. */
static void sbfb_started(bc_sbfb_state *s)
{
    bc_sbfb_init(s);
    bc_sbfb_output o = feed(s, 0.0, 3.0, 500.0, BC_SUP_CSM);
    assert_true(o.p0_known);
    assert_near(o.p0_kpa, 500.0, 0.0);
}

static void sbfb_p0_is_first_pressure_stable_for_3s(void **state)
{
    (void)state;
    bc_sbfb_state s;
    bc_sbfb_init(&s);
    assert_false(feed(&s, 0.0, 2.0, 380.0, BC_SUP_CSM).p0_known); /* below 400 */
    assert_false(feed(&s, 2.5, 4.5, 490.0, BC_SUP_CSM).p0_known); /* 2 s only */
    assert_false(feed(&s, 5.0, 7.5, 515.0, BC_SUP_CSM).p0_known); /* +25: restart */
    bc_sbfb_output o = at(&s, 8.0, 510.0, BC_SUP_CSM);            /* within 20 of 515 for 3 s */
    assert_true(o.p0_known);
    assert_near(o.p0_kpa, 510.0, 0.0);
}

/* Once per second: +1.5 above p0, -0.5 within 30 below, nothing when
 * braking (p <= p0 - 30); p limited to 550 kPa, so from 502.5 at 600 kPa
 * p0 climbs to 549 (t = 39 s), overshoots to 550.5 and settles at 550
 * (hand sequence). */
static void sbfb_p0_adapts_once_per_second(void **state)
{
    (void)state;
    bc_sbfb_state s;
    sbfb_started(&s);
    assert_near(at(&s, 3.5, 505.0, BC_SUP_CSM).p0_kpa, 500.0, 0.0);
    assert_near(feed(&s, 4.0, 4.5, 505.0, BC_SUP_CSM).p0_kpa, 501.5, 0.0);
    assert_near(at(&s, 5.0, 505.0, BC_SUP_CSM).p0_kpa, 503.0, 0.0);
    assert_near(at(&s, 6.0, 490.0, BC_SUP_CSM).p0_kpa, 502.5, 0.0);
    assert_near(at(&s, 7.0, 460.0, BC_SUP_CSM).p0_kpa, 502.5, 0.0);
    assert_near(at(&s, 8.0, 502.5, BC_SUP_CSM).p0_kpa, 502.5, 0.0);
    assert_near(feed(&s, 9.0, 40.0, 600.0, BC_SUP_CSM).p0_kpa, 550.5, 0.0);
    assert_near(feed(&s, 40.5, 45.0, 600.0, BC_SUP_CSM).p0_kpa, 550.0, 0.0);
}

/* p0 = 500: p1 = 470, p2 = 440, p3 = 350. In CSM T_bs is unchanged; in
 * TSM the feedback activates at p <= p1 with T_bs (p - p3)/(p0 - p3):
 * 10 s * 120/150 = 8 s; it stays active above p1 (130/150 -> 8.667 s) and
 * is capped at T_bs above p0. */
static void sbfb_activates_at_p1_and_scales_t_bs(void **state)
{
    (void)state;
    bc_sbfb_state s;
    sbfb_started(&s);
    bc_sbfb_output o = at(&s, 3.1, 460.0, BC_SUP_CSM);
    assert_near(bc_sbfb_t_bs1_s(&o, 10.0), 10.0, 0.0);
    o = at(&s, 3.2, 475.0, BC_SUP_TSM);
    assert_false(o.feedback_active);
    assert_near(bc_sbfb_t_bs1_s(&o, 10.0), 10.0, 0.0);
    o = at(&s, 3.3, 470.0, BC_SUP_TSM);
    assert_true(o.feedback_active);
    assert_true(o.lock_display);
    assert_near(bc_sbfb_t_bs1_s(&o, 10.0), 8.0, 1e-12);
    assert_near(bc_sbfb_t_bs2_s(&o, 10.0), 8.0, 1e-12);
    o = at(&s, 3.4, 480.0, BC_SUP_TSM);
    assert_true(o.feedback_active);
    assert_false(o.lock_display);
    assert_near(bc_sbfb_t_bs1_s(&o, 10.0), 10.0 * 130.0 / 150.0, 1e-12);
    o = at(&s, 3.5, 510.0, BC_SUP_TSM);
    assert_near(bc_sbfb_t_bs1_s(&o, 10.0), 10.0, 0.0);
}

/* T_bs = 3 s at p = 445: 3 * 95/150 = 1.9 s for T_bs1, T_bs2 held at 2 s;
 * and T_bs2 is never below 2 s, even with no feedback effect (T_bs 1.5). */
static void sbfb_t_bs2_never_below_2s(void **state)
{
    (void)state;
    bc_sbfb_state s;
    sbfb_started(&s);
    bc_sbfb_output o = at(&s, 3.1, 445.0, BC_SUP_TSM);
    assert_near(bc_sbfb_t_bs1_s(&o, 3.0), 1.9, 1e-12);
    assert_near(bc_sbfb_t_bs2_s(&o, 3.0), 2.0, 0.0);
    o = at(&s, 3.2, 500.0, BC_SUP_CSM);
    assert_near(bc_sbfb_t_bs1_s(&o, 1.5), 1.5, 0.0);
    assert_near(bc_sbfb_t_bs2_s(&o, 1.5), 2.0, 0.0);
}

/* At p <= p2 = 440: T_bs1 = 0, T_bs2 = 2 s, kept when p recovers and into
 * RSM from TSM; reset in CSM, and on entering RSM from CSM or TSM from
 * RSM. */
static void sbfb_locks_below_p2_until_reset(void **state)
{
    (void)state;
    bc_sbfb_state s;
    sbfb_started(&s);
    bc_sbfb_output o = at(&s, 3.1, 440.0, BC_SUP_TSM);
    assert_true(o.locked);
    assert_near(bc_sbfb_t_bs1_s(&o, 10.0), 0.0, 0.0);
    assert_near(bc_sbfb_t_bs2_s(&o, 10.0), 2.0, 0.0);
    assert_true(at(&s, 3.2, 500.0, BC_SUP_TSM).locked);
    assert_true(at(&s, 3.3, 500.0, BC_SUP_RSM).locked);
    o = at(&s, 3.4, 500.0, BC_SUP_CSM);
    assert_false(o.locked);
    assert_near(bc_sbfb_t_bs1_s(&o, 10.0), 10.0, 0.0);
    assert_true(at(&s, 3.5, 440.0, BC_SUP_RSM).locked);
    o = at(&s, 3.6, 500.0, BC_SUP_TSM);
    assert_false(o.locked);
    assert_false(o.feedback_active);
}

/* Display locks: at the lock the previously displayed values are held;
 * a locked value is shown while the computed one is not lower, unlocks
 * when it drops below; all unlock when the MRDT changes. */
static void sbfb_display_locked_values_never_rise(void **state)
{
    (void)state;
    bc_sbfb_state s;
    sbfb_started(&s);
    bc_sbfb_display d, c = {KMH(100), KMH(110), 900.0};
    at(&s, 3.1, 500.0, BC_SUP_TSM);
    assert_int_equal(bc_sbfb_display_update(&s, &c, true, 7u, &d), 0);
    assert_true(at(&s, 3.2, 470.0, BC_SUP_TSM).lock_display); /* T_bs1 drops */
    c = (bc_sbfb_display){KMH(104), KMH(114), 950.0};
    assert_int_equal(bc_sbfb_display_update(&s, &c, true, 7u, &d), 0);
    assert_near(d.v_permitted_mps, KMH(100), 0.0);
    assert_near(d.v_sbi_mps, KMH(110), 0.0);
    assert_near(d.target_distance_m, 900.0, 0.0);
    c = (bc_sbfb_display){KMH(99), KMH(112), 950.0};
    assert_int_equal(bc_sbfb_display_update(&s, &c, true, 7u, &d), 0);
    assert_near(d.v_permitted_mps, KMH(99), 0.0);
    assert_near(d.v_sbi_mps, KMH(110), 0.0);
    c = (bc_sbfb_display){KMH(101), KMH(112), 950.0};
    assert_int_equal(bc_sbfb_display_update(&s, &c, true, 7u, &d), 0);
    assert_near(d.v_permitted_mps, KMH(101), 0.0); /* unlocked, free to rise */
    assert_near(d.target_distance_m, 900.0, 0.0);
    assert_int_equal(bc_sbfb_display_update(&s, &c, true, 8u, &d), 0);
    assert_near(d.v_sbi_mps, KMH(112), 0.0);
    assert_near(d.target_distance_m, 950.0, 0.0);
}

static void sbfb_fictive_pipe_pressure_from_cylinder(void **state)
{
    (void)state;
    assert_near(bc_sbfb_fictive_pipe_kpa(200.0, 2.5), 420.0, 1e-12);
    bc_sbfb_state s;
    bc_sbfb_init(&s);
    bc_sbfb_output o;
    assert_int_equal(bc_sbfb_cycle(&s, 1.0, 500.0, BC_SUP_CSM, &o), 0);
    assert_int_equal(bc_sbfb_cycle(&s, 0.5, 500.0, BC_SUP_CSM, &o), -EINVAL);
    assert_int_equal(bc_sbfb_cycle(&s, 1.5, NAN, BC_SUP_CSM, &o), -EINVAL);
}

#define N_ROWS (sizeof rows / sizeof rows[0])

int main(void)
{
    static const struct CMUnitTest fixed[] = {
        cmocka_unit_test(mrdt_is_lowest_permitted_speed_with_passed_i),
        cmocka_unit_test(mrdt_kept_until_lower_or_equal_speed),
        cmocka_unit_test(mrdt_replaced_by_masked_target),
        cmocka_unit_test(eoa_svl_target_distance_is_the_nearer_of_both),
        cmocka_unit_test(trip_when_min_safe_front_passes_eoa),
        cmocka_unit_test(bad_input_is_rejected_and_state_untouched),
        cmocka_unit_test(same_inputs_give_identical_outputs),
        cmocka_unit_test(sbfb_p0_is_first_pressure_stable_for_3s),
        cmocka_unit_test(sbfb_p0_adapts_once_per_second),
        cmocka_unit_test(sbfb_activates_at_p1_and_scales_t_bs),
        cmocka_unit_test(sbfb_t_bs2_never_below_2s),
        cmocka_unit_test(sbfb_locks_below_p2_until_reset),
        cmocka_unit_test(sbfb_display_locked_values_never_rise),
        cmocka_unit_test(sbfb_fictive_pipe_pressure_from_cylinder),
    };
    enum { N_FIXED = sizeof fixed / sizeof fixed[0] };
    static struct CMUnitTest tests[N_ROWS + N_FIXED];
    for (size_t i = 0; i < N_ROWS; i++) {
        struct CMUnitTest t = {rows[i].name, run_row, NULL, NULL, (void *)&rows[i]};
        tests[i] = t;
    }
    for (size_t i = 0; i < N_FIXED; i++)
        tests[N_ROWS + i] = fixed[i];
    return _cmocka_run_group_tests("supervise", tests, N_ROWS + N_FIXED, NULL, NULL);
}
