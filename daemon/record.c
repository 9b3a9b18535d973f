/* The record of a daemon run (--record OUT.jsonl): every published sample
 * as one JSON line, formatted so that two runs with the same inputs give
 * byte-identical files (fixed key order, %.17g numbers, null for NaN, the
 * time base of docs/daemon.md "Time": the replayed log's own timestamps in
 * a replay, the UNIX epoch live). */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>

#include "daemon.h"

static void num(FILE *f, const char *key, double x)
{
    if (isfinite(x))
        fprintf(f, ",\"%s\":%.17g", key, x);
    else
        fprintf(f, ",\"%s\":null", key);
}

static const char *const target_kinds[] = {"eoa_svl", "loa", "mrsp"};

static void flag(FILE *f, const char *key, bool b)
{
    fprintf(f, ",\"%s\":%s", key, b ? "true" : "false");
}

void bc_record_limits(FILE *f, const bc_daemon *d, int64_t now_ns, const bc_onboard_output *o)
{
    fprintf(f,
            "{\"topic\":\"SupervisionLimits\",\"train_id\":\"%s\",\"cycle\":%" PRIu64
            ",\"time_ns\":%" PRId64 ",\"curves_version\":%" PRIu32,
            d->train_id_json, o->cycle, bc_daemon_epoch_ns(d, now_ns), d->curves_version);
    fprintf(f, ",\"monitoring\":\"%s\",\"status\":\"%s\",\"safe_reason\":\"%s\"",
            bc_sup_monitoring_name(o->monitoring), bc_sup_status_name(o->status),
            bc_safe_reason_name(o->safe_reason));
    flag(f, "warning", o->warning);
    flag(f, "tco", o->tco);
    flag(f, "sb", o->sb);
    flag(f, "eb", o->eb);
    flag(f, "trip", o->trip);
    num(f, "v_est_mps", d->latch.have_speed ? d->latch.v_mps : NAN);
    num(f, "front_m", d->latch.have_position ? d->latch.front_m : NAN);
    num(f, "v_mrsp_mps", o->v_mrsp_mps);
    num(f, "v_permitted_mps", o->v_permitted_mps);
    num(f, "v_warning_mps", o->v_warning_mps);
    num(f, "v_sbi_mps", o->v_sbi_mps);
    num(f, "v_ebi_mps", o->v_ebi_mps);
    num(f, "v_release_mps", o->v_release_mps);
    num(f, "v_target_mps", o->v_target_mps);
    num(f, "target_distance_m", o->target_distance_m);
    num(f, "indication_distance_m", o->indication_distance_m);
    fprintf(f, ",\"mrdt_index\":%d", o->mrdt);
    double est, lo, hi;
    bc_daemon_front(d, &est, &lo, &hi);
    num(f, "d_min_safe_front_m", lo);
    num(f, "d_max_safe_front_m", hi);
    num(f, "target_location_m", o->mrdt >= 0 ? bc_onboard_target_location_m(d->ob, o->mrdt) : NAN);
    fputs("}\n", f);
}

void bc_record_curves(FILE *f, const bc_daemon *d, int64_t now_ns)
{
    static const char *const model_names[] = {"lambda", "gamma", "physics"};
    const bc_onboard *ob = d->ob;
    fprintf(f,
            "{\"topic\":\"BrakingCurves\",\"train_id\":\"%s\",\"time_ns\":%" PRId64
            ",\"curves_version\":%" PRIu32 ",\"model_source\":\"%s\",\"targets\":[",
            d->train_id_json, bc_daemon_epoch_ns(d, now_ns), d->curves_version,
            model_names[d->model_source]);
    for (int i = 0; i < ob->n_targets; i++) {
        bc_curve_point pts[64];
        int n = bc_onboard_sample_curves(ob, i, bc_kmh_to_mps(5.0), 64, pts);
        fprintf(f, "%s{\"kind\":\"%s\",\"location_m\":%.17g", i ? "," : "",
                target_kinds[ob->targets[i].kind], bc_onboard_target_location_m(ob, i));
        num(f, "v_target_mps", ob->targets[i].speed_mps);
        fputs(",\"points\":[", f);
        for (int k = 0; k < n; k++) {
            fprintf(f, "%s{\"v_mps\":%.17g", k ? "," : "", pts[k].v_mps);
            num(f, "ebd_m", pts[k].ebd_m);
            num(f, "ebi_m", pts[k].ebi_m);
            num(f, "sbd_m", pts[k].sbd_m);
            num(f, "sbi_m", pts[k].sbi_m);
            num(f, "w_m", pts[k].w_m);
            num(f, "p_m", pts[k].p_m);
            num(f, "i_m", pts[k].i_m);
            fputc('}', f);
        }
        fputs("]}", f);
    }
    fputs("]}\n", f);
}

void bc_record_health(FILE *f, const bc_daemon *d, int64_t now_ns)
{
    fprintf(f,
            "{\"topic\":\"Health\",\"train_id\":\"%s\",\"time_ns\":%" PRId64
            ",\"last_cycle\":%" PRIu64 ",\"inputs\":{",
            d->train_id_json, bc_daemon_epoch_ns(d, now_ns), d->ob->cycle);
    for (int k = 0; k < BC_INPUT_KINDS; k++) {
        const bc_input_stats *s = &d->latch.stats[k];
        fprintf(f, "%s\"%s\":{\"accepted\":%" PRIu64, k ? "," : "",
                bc_input_kind_name((bc_input_kind)k), s->accepted);
        for (int r = 0; r < BC_REJECT_REASONS; r++)
            if (s->rejected[r])
                fprintf(f, ",\"%s\":%" PRIu64, bc_reject_reason_name((bc_reject_reason)r),
                        s->rejected[r]);
        /* zero counts are left out, so that a record of clean inputs stays
         * as it was before these counters existed */
        if (s->lost)
            fprintf(f, ",\"lost\":%" PRIu64, s->lost);
        if (s->superseded)
            fprintf(f, ",\"superseded\":%" PRIu64, s->superseded);
        fputc('}', f);
    }
    fputc('}', f);
    if (!d->as_fast_as_possible) {
        /* real time only: a replay as fast as possible has no cycle times,
         * and its record stays byte-identical between runs */
        bc_cycle_summary cs;
        bc_cycle_stats_summarize(&d->cycle_stats, &cs);
        fprintf(f,
                ",\"cycle_overruns\":%" PRIu64 ",\"missed_deadlines\":%" PRIu64
                ",\"stats_cycles\":%" PRIu32 ",\"cycle_time_median_us\":%" PRIu32
                ",\"cycle_time_p99_us\":%" PRIu32 ",\"cycle_time_max_us\":%" PRIu32,
                d->cycle_stats.overruns, d->cycle_stats.missed_deadlines, cs.n, cs.median_us,
                cs.p99_us, cs.max_us);
    }
    fputs("}\n", f);
}

void bc_json_escape(const char *s, char *out, size_t n)
{
    size_t k = 0;
    for (; *s && k + 7 <= n; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            out[k++] = '\\';
            out[k++] = (char)c;
        } else if (c < 0x20 || c == 0x7f) {
            k += (size_t)snprintf(out + k, n - k, "\\u%04x", c);
        } else
            out[k++] = (char)c;
    }
    if (n)
        out[k < n ? k : n - 1] = '\0';
}

/* The first line a run appends: where one run ends and the next begins in
 * an appended record, and how the run started (docs/daemon.md). */
void bc_record_start(FILE *f, const bc_daemon *d, int64_t now_ns)
{
    const bc_restart *r = &d->rs;
    fprintf(f,
            "{\"topic\":\"Start\",\"train_id\":\"%s\",\"time_ns\":%" PRId64
            ",\"replay\":%s,\"state\":\"%s\",\"trip_restored\":%s",
            d->train_id_json, bc_daemon_epoch_ns(d, now_ns), d->replay ? "true" : "false",
            bc_state_origin_name(r->origin), r->restored.trip ? "true" : "false");
    flag(f, "wait_standstill", r->need_standstill);
    flag(f, "wait_dds_ma", r->need_dds_ma);
    if (d->replay) /* the replayed log's first frame: the run's time zero */
        fprintf(f, ",\"log_start_ns\":%" PRId64, d->can.log_t0_us * 1000);
    fputs("}\n", f);
}

/* The track the cycle supervises (the DDS TrackProfile). */
void bc_record_track(FILE *f, const bc_daemon *d, int64_t now_ns)
{
    static const char *const release_names[] = {"none", "fixed", "national", "onboard"};
    const bc_track *tr = &d->ob->sc.track;
    bool eoa = tr->target.kind == BC_TARGET_EOA_SVL;
    fprintf(f,
            "{\"topic\":\"TrackProfile\",\"train_id\":\"%s\",\"time_ns\":%" PRId64
            ",\"curves_version\":%" PRIu32 ",\"level\":%d,\"target_kind\":\"%s\"",
            d->train_id_json, bc_daemon_epoch_ns(d, now_ns), d->curves_version, tr->level,
            target_kinds[tr->target.kind]);
    num(f, "eoa_m", eoa ? tr->target.eoa_m : tr->target.location_m);
    num(f, "svl_m", eoa ? tr->target.svl_m : NAN);
    num(f, "v_target_mps", eoa ? 0.0 : tr->target.speed_mps);
    fprintf(f, ",\"release_kind\":\"%s\",\"gradients\":[", release_names[tr->release.kind]);
    for (int i = 0; i < tr->n_gradients; i++)
        fprintf(f, "%s{\"from_m\":%.17g,\"permille\":%.17g}", i ? "," : "", tr->gradients[i].from_m,
                tr->gradients[i].permille);
    fputs("],\"mrsp\":[", f);
    for (int i = 0; i < tr->n_mrsp; i++)
        fprintf(f, "%s{\"from_m\":%.17g,\"speed_mps\":%.17g}", i ? "," : "", tr->mrsp[i].from_m,
                tr->mrsp[i].speed_mps);
    fputs("]}\n", f);
}
